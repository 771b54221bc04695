// The shipped characters (assets/measurements/*.json are written from this table by
// `egomap assets`). Table 1 characters use the appendix values exactly (cm -> m).
#include "egomap/generator.h"

namespace egomap {
namespace {

BodyMeasurements Table1(float h, float al, float uar, float lar, float ll, float ulr, float llr,
                        float bt) {
  BodyMeasurements m;
  m.height = h / 100.0f;
  m.armLength = al / 100.0f;
  m.upperArmRadius = uar / 100.0f;
  m.lowerArmRadius = lar / 100.0f;
  m.legLength = ll / 100.0f;
  m.upperLegRadius = ulr / 100.0f;
  m.lowerLegRadius = llr / 100.0f;
  m.bellyThickness = bt / 100.0f;
  return m;
}

}  // namespace

std::vector<ShippedCharacter> ShippedCharacters() {
  std::vector<ShippedCharacter> out;
  out.push_back({"performer", BodyMeasurements(),
                 "adult of average proportions, the default source of every motion"});
  BodyMeasurements child = Table1(120, 38, 5, 4, 48, 6, 5, 17);
  child.headSize = 0.20f;  // a child's head is a larger share of its height
  out.push_back({"child", child, "appendix Table 1 child (C), with a child's head size"});
  BodyMeasurements alien = Table1(152, 42, 3, 2, 66, 5, 2, 27);
  alien.headSize = 0.24f;
  out.push_back({"alien", alien, "appendix Table 1 alien (A): thin limbs, big belly, big head"});
  BodyMeasurements woman = Table1(168, 51, 5, 4, 80, 8, 4, 16);
  woman.hipWidth = 0.19f;  // thick thighs (ULR 8 cm) need wider hip joints not to merge
  woman.shoulderWidth = 0.34f;
  out.push_back({"woman", woman, "appendix Table 1 woman (W)"});
  BodyMeasurements longarms = Table1(175, 95, 4.5f, 3.5f, 84, 8, 5.5f, 42);
  out.push_back({"longarms", longarms,
                 "stress case: very long arms (0.95 m) and a large belly (0.42 m deep)"});
  BodyMeasurements bighead = Table1(150, 32, 4, 3.2f, 60, 7, 5, 20);
  bighead.headSize = 0.38f;
  out.push_back({"bighead", bighead, "stress case: very short arms (0.32 m) and a big head"});
  return out;
}

}  // namespace egomap
