// BVH writer: the skeleton as HIERARCHY, the clip sampled at its frame rate as MOTION,
// rotations as absolute local rotations in ZXY Euler angles (docs/io-bvh.md, "Writer").
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "egomap/io.h"

namespace egomap {
namespace {

constexpr double kRadToDeg = 57.295779513082320876798154814105;

// Trailing zeros are dropped; "-0" becomes "0".
void AppendNumber(double v, const char* format, std::string* out) {
  char buffer[48];
  int len = std::snprintf(buffer, sizeof buffer, format, v);
  if (len <= 0 || len >= static_cast<int>(sizeof buffer)) {
    out->append("0");
    return;
  }
  bool hasDot = false, hasExponent = false;
  for (int i = 0; i < len; ++i) {
    if (buffer[i] == '.') hasDot = true;
    if (buffer[i] == 'e' || buffer[i] == 'E') hasExponent = true;
  }
  if (hasDot && !hasExponent) {
    while (len > 0 && buffer[len - 1] == '0') --len;
    if (len > 0 && buffer[len - 1] == '.') --len;
  }
  if ((len == 2 && buffer[0] == '-' && buffer[1] == '0') || len == 0) {
    out->append("0");
    return;
  }
  out->append(buffer, static_cast<size_t>(len));
}
// The shortest of 6..9 significant digits that reads back (times unitScale) as the same float
// metres, so 0.15f m is written "15" cm rather than "15.0000006".
void AppendPosition(float metres, float unitScale, std::string* out) {
  const double units = static_cast<double>(metres) / static_cast<double>(unitScale);
  for (const char* format : {"%.6g", "%.7g", "%.8g"}) {
    char buffer[48];
    std::snprintf(buffer, sizeof buffer, format, units);
    double parsed = std::strtod(buffer, nullptr);
    float back = static_cast<float>(static_cast<double>(static_cast<float>(parsed)) *
                                    static_cast<double>(unitScale));
    if (back == metres) {
      AppendNumber(units, format, out);
      return;
    }
  }
  AppendNumber(units, "%.9g", out);
}
void AppendAngle(double v, std::string* out) { AppendNumber(v, "%.6f", out); }

// Euler angles (degrees) of q for the channels "Zrotation Xrotation Yrotation", i.e.
// R = Rz(z) * Rx(x) * Ry(y). At gimbal lock (x = +-90 degrees) y is set to 0.
glm::dvec3 EulerZxyDegrees(const glm::quat& qFloat) {
  glm::dquat q(qFloat);
  double len = glm::length(q);
  q = len > 0.0 ? q / len : glm::dquat(1.0, 0.0, 0.0, 0.0);
  const glm::dmat3 m = glm::mat3_cast(q);  // m[column][row]
  // R = Rz Rx Ry has R21 = sin x, R01 = -sin z cos x, R11 = cos z cos x,
  // R20 = -cos x sin y, R22 = cos x cos y (rows, columns from 0).
  const double r21 = m[1][2], r01 = m[1][0], r11 = m[1][1], r20 = m[0][2], r22 = m[2][2];
  const double cosX = std::sqrt(r01 * r01 + r11 * r11);
  double x = std::atan2(r21, cosX), y = 0.0, z = 0.0;
  if (cosX > 1e-9) {
    z = std::atan2(-r01, r11);
    y = std::atan2(-r20, r22);
  } else {
    // Locked: only z +- y is defined; with y = 0, R00 = cos z and R10 = sin z.
    z = std::atan2(m[0][1], m[0][0]);
  }
  return glm::dvec3(x, y, z) * kRadToDeg;
}

// Of the two Euler triples of the same rotation, (x, y, z) and (180 - x, y + 180, z + 180), and
// their 360-degree turns, the one nearest the previous frame: curves stay continuous for tools
// that interpolate the angles themselves.
glm::dvec3 NearestEuler(const glm::dvec3& euler, const glm::dvec3& previous) {
  auto unwrap = [&](glm::dvec3 v) {
    for (int k = 0; k < 3; ++k) v[k] += 360.0 * std::round((previous[k] - v[k]) / 360.0);
    return v;
  };
  const glm::dvec3 a = unwrap(euler);
  const glm::dvec3 b = unwrap(glm::dvec3(180.0 - euler.x, euler.y + 180.0, euler.z + 180.0));
  auto distance = [&](const glm::dvec3& v) {
    return std::fabs(v.x - previous.x) + std::fabs(v.y - previous.y) + std::fabs(v.z - previous.z);
  };
  return distance(b) < distance(a) ? b : a;
}

std::string SafeName(const std::string& name, int index) {
  std::string s;
  for (char c : name) {
    bool bad = c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '{' || c == '}' ||
               static_cast<unsigned char>(c) < 32;
    s += bad ? '_' : c;
  }
  if (s.empty()) s = "joint" + std::to_string(index);
  return s;
}

bool EndsWithEnd(const std::string& name) {
  if (name.size() < 4) return false;
  std::string tail = name.substr(name.size() - 4);
  for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return tail == "_end";
}

void Indent(int depth, std::string* out) {
  out->append(static_cast<size_t>(std::min(depth, 32)), '\t');
}

void AppendOffset(const glm::vec3& t, float unitScale, int depth, std::string* out) {
  Indent(depth, out);
  out->append("OFFSET ");
  AppendPosition(t.x, unitScale, out);
  out->push_back(' ');
  AppendPosition(t.y, unitScale, out);
  out->push_back(' ');
  AppendPosition(t.z, unitScale, out);
  out->push_back('\n');
}

void AppendEndSite(const glm::vec3& offset, float unitScale, int depth, std::string* out) {
  Indent(depth, out);
  out->append("End Site\n");
  Indent(depth, out);
  out->append("{\n");
  AppendOffset(offset, unitScale, depth + 1, out);
  Indent(depth, out);
  out->append("}\n");
}

// Every frame's local transforms, frame after frame.
Status SampleFrames(const Skeleton& skeleton, const AnimationClip& clip, int frames,
                    std::vector<Transform>* sampled) {
  const int n = skeleton.jointCount();
  sampled->resize(static_cast<size_t>(frames) * n);
  for (int f = 0; f < frames; ++f) {
    float time =
        std::min(static_cast<float>(f / static_cast<double>(clip.frameRate)), clip.duration);
    EGOMAP_RETURN_IF_ERROR(SampleClip(skeleton, clip, time,
                                      Span<Transform>(&(*sampled)[static_cast<size_t>(f) * n], n)));
  }
  return Status::Ok();
}

// The joints that have a track, and the non-root joints whose translation leaves the rest.
void AnimatedAndMoving(const Skeleton& skeleton, const AnimationClip& clip,
                       const std::vector<Transform>& sampled, int frames,
                       std::vector<char>* animated, std::vector<char>* moves) {
  const int n = skeleton.jointCount();
  animated->assign(n, 0);
  moves->assign(n, 0);
  for (const Track& track : clip.tracks)
    if (track.joint >= 0 && track.joint < n) (*animated)[track.joint] = 1;
  for (int j = 0; j < n; ++j) {
    if (skeleton.parents[j] < 0) continue;
    const glm::vec3& rest = skeleton.restLocal[j].translation;
    const float tolerance = 1e-7f * (1.0f + glm::length(rest));
    for (int f = 0; f < frames && !(*moves)[j]; ++f)
      if (glm::length(sampled[static_cast<size_t>(f) * n + j].translation - rest) > tolerance)
        (*moves)[j] = 1;
  }
}

// The HIERARCHY section; returns the joints in the order their channels appear, with their
// channel count (6 = position + rotation).
std::vector<std::pair<int, int>> AppendHierarchy(const Skeleton& skeleton,
                                                 const std::vector<char>& animated,
                                                 const std::vector<char>& moves, float unitScale,
                                                 std::string* out) {
  const int n = skeleton.jointCount();
  std::vector<std::vector<int>> children(n);
  for (int j = 0; j < n; ++j)
    if (skeleton.parents[j] >= 0) children[skeleton.parents[j]].push_back(j);
  out->append("HIERARCHY\n");
  std::vector<std::pair<int, int>> channelOrder;
  struct Open {
    int joint;
    size_t next;
  };
  std::vector<Open> stack;
  for (int root = 0; root < n; ++root) {
    if (skeleton.parents[root] >= 0) continue;
    // The root OFFSET is zero (the CMU convention) so every reader agrees that the root
    // channels are absolute; the other OFFSETs are the rest translations.
    out->append("ROOT " + SafeName(skeleton.names[root], root) + "\n{\n");
    AppendOffset(glm::vec3(0.0f), unitScale, 1, out);
    out->append("\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n");
    channelOrder.emplace_back(root, 6);
    stack.push_back({root, 0});
    while (!stack.empty()) {
      Open& top = stack.back();
      const int depth = static_cast<int>(stack.size());
      if (top.next < children[top.joint].size()) {
        const int c = children[top.joint][top.next++];
        const Transform& rest = skeleton.restLocal[c];
        if (children[c].empty() && EndsWithEnd(skeleton.names[c]) && !animated[c] && !moves[c]) {
          AppendEndSite(rest.translation, unitScale, depth, out);
          continue;
        }
        Indent(depth, out);
        out->append("JOINT " + SafeName(skeleton.names[c], c) + "\n");
        Indent(depth, out);
        out->append("{\n");
        AppendOffset(rest.translation, unitScale, depth + 1, out);
        Indent(depth + 1, out);
        out->append(moves[c]
                        ? "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                        : "CHANNELS 3 Zrotation Xrotation Yrotation\n");
        channelOrder.emplace_back(c, moves[c] ? 6 : 3);
        stack.push_back({c, 0});
        continue;
      }
      // A leaf JOINT gets a zero-length End Site: it adds no lowest joint and no bone.
      if (children[top.joint].empty()) AppendEndSite(glm::vec3(0.0f), unitScale, depth, out);
      Indent(depth - 1, out);
      out->append("}\n");
      stack.pop_back();
    }
  }
  return channelOrder;
}

// The MOTION section: per frame the channels in hierarchy order, Euler angles kept continuous.
void AppendMotion(const AnimationClip& clip, const std::vector<Transform>& sampled, int n,
                  int frames, const std::vector<std::pair<int, int>>& channelOrder,
                  float unitScale, std::string* out) {
  out->append("MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: ");
  AppendNumber(1.0 / static_cast<double>(clip.frameRate), "%.9g", out);
  out->push_back('\n');
  std::vector<glm::dvec3> previousEuler(n, glm::dvec3(0.0));
  for (int f = 0; f < frames; ++f) {
    const Transform* local = &sampled[static_cast<size_t>(f) * n];
    bool first = true;
    for (const auto& [joint, count] : channelOrder) {
      if (count == 6) {
        for (int k = 0; k < 3; ++k) {
          if (!first) out->push_back(' ');
          first = false;
          AppendPosition(local[joint].translation[k], unitScale, out);
        }
      }
      glm::dvec3 euler = EulerZxyDegrees(local[joint].rotation);
      if (f > 0) euler = NearestEuler(euler, previousEuler[joint]);
      previousEuler[joint] = euler;
      const double zxy[3] = {euler.z, euler.x, euler.y};
      for (double angle : zxy) {
        if (!first) out->push_back(' ');
        first = false;
        AppendAngle(angle, out);
      }
    }
    out->push_back('\n');
  }
}

}  // namespace

Expected<std::string> WriteBvh(const Skeleton& skeleton, const AnimationClip& clip,
                               float unitScale) {
  EGOMAP_RETURN_IF_ERROR(skeleton.Validate());
  const int n = skeleton.jointCount();
  if (n == 0) return Status::Error("WriteBvh: the skeleton has no joints");
  if (!std::isfinite(unitScale) || unitScale <= 0.0f)
    return Status::Error("WriteBvh: unitScale must be a positive number of metres per unit");
  if (!std::isfinite(clip.frameRate) || clip.frameRate <= 0.0f)
    return Status::Error("WriteBvh: clip '" + clip.name + "' has no positive frame rate");
  const int frames = clip.frameCount();
  // Sample every frame first: which joints need position channels depends on the whole clip.
  std::vector<Transform> sampled;
  EGOMAP_RETURN_IF_ERROR(SampleFrames(skeleton, clip, frames, &sampled));
  std::vector<char> animated, moves;
  AnimatedAndMoving(skeleton, clip, sampled, frames, &animated, &moves);
  std::string out;
  out.reserve(static_cast<size_t>(n) * 96 + static_cast<size_t>(frames) * n * 30);
  const std::vector<std::pair<int, int>> channelOrder =
      AppendHierarchy(skeleton, animated, moves, unitScale, &out);
  AppendMotion(clip, sampled, n, frames, channelOrder, unitScale, &out);
  return out;
}

}  // namespace egomap
