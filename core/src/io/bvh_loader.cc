// BVH loader: HIERARCHY / MOTION parser with its own tokenizer (no iostreams, no
// recursion), then the conventions of docs/io-bvh.md: root position mode, units, rest pose, floor.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "egomap/io.h"

namespace egomap {
namespace {

// Nesting deeper than this is refused: real humanoid files are ~20 deep (docs/io-bvh.md).
constexpr int kMaxBvhDepth = 256;
constexpr double kPi = 3.14159265358979323846;

enum Channel : uint8_t { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

struct Token {
  const char* begin = nullptr;
  const char* end = nullptr;
  int line = 0;
  bool eof() const { return begin == end; }
  size_t size() const { return static_cast<size_t>(end - begin); }
  bool Is(const char* keyword) const {  // case-insensitive keyword match
    size_t n = std::strlen(keyword);
    if (size() != n) return false;
    for (size_t i = 0; i < n; ++i)
      if (std::tolower(static_cast<unsigned char>(begin[i])) !=
          std::tolower(static_cast<unsigned char>(keyword[i])))
        return false;
    return true;
  }
  std::string Text() const { return std::string(begin, end); }
};

// Whitespace-separated tokens; '{' and '}' are tokens on their own. Lines count "\n", "\r\n"
// and a lone "\r".
class Tokenizer {
 public:
  Tokenizer(const char* begin, const char* end) : pos_(begin), end_(end) {
    if (end_ - pos_ >= 3 && static_cast<unsigned char>(pos_[0]) == 0xEF &&
        static_cast<unsigned char>(pos_[1]) == 0xBB && static_cast<unsigned char>(pos_[2]) == 0xBF)
      pos_ += 3;  // UTF-8 byte order mark
  }

  Token Next() {
    SkipSpace();
    Token t;
    t.line = line_;
    t.begin = pos_;
    if (pos_ == end_) {
      t.end = pos_;
      t.line = lastLine_;  // errors at the end of the file name its last line
      return t;
    }
    lastLine_ = line_;
    if (*pos_ == '{' || *pos_ == '}') {
      ++pos_;
    } else {
      while (pos_ != end_ && !IsSpace(*pos_) && *pos_ != '{' && *pos_ != '}') ++pos_;
    }
    t.end = pos_;
    return t;
  }

  Token Peek() {
    const char* savedPos = pos_;
    int savedLine = line_, savedLastLine = lastLine_;
    Token t = Next();
    pos_ = savedPos;
    line_ = savedLine;
    lastLine_ = savedLastLine;
    return t;
  }

  int line() const { return line_; }
  size_t remaining() const { return static_cast<size_t>(end_ - pos_); }

 private:
  static bool IsSpace(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v' || c == '\0';
  }
  void SkipSpace() {
    while (pos_ != end_ && IsSpace(*pos_)) {
      if (*pos_ == '\n') {
        ++line_;
      } else if (*pos_ == '\r' && (pos_ + 1 == end_ || pos_[1] != '\n')) {
        ++line_;
      }
      ++pos_;
    }
  }
  const char* pos_;
  const char* end_;
  int line_ = 1;
  int lastLine_ = 1;
};

enum class NumberResult { kOk, kNotNumber, kNotFinite };

// Decimal number with optional sign, fraction and exponent, the whole token. Own parser: strtod
// depends on the locale and std::from_chars(double) is missing from Emscripten's libc++.
NumberResult ParseNumber(const char* p, const char* end, double* out) {
  static const double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                  1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                  1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* start = p;
  bool negative = false;
  if (p != end && (*p == '+' || *p == '-')) negative = *p++ == '-';
  uint64_t mantissa = 0;
  int digits = 0, significant = 0, exponent = 0;
  while (p != end && *p >= '0' && *p <= '9') {
    if (significant < 19) {
      mantissa = mantissa * 10 + static_cast<uint64_t>(*p - '0');
      if (mantissa != 0) ++significant;
    } else {
      ++exponent;  // digits beyond 19 only scale the value
    }
    ++digits;
    ++p;
  }
  if (p != end && *p == '.') {
    ++p;
    while (p != end && *p >= '0' && *p <= '9') {
      if (significant < 19) {
        mantissa = mantissa * 10 + static_cast<uint64_t>(*p - '0');
        if (mantissa != 0) ++significant;
        --exponent;
      }
      ++digits;
      ++p;
    }
  }
  if (digits == 0) {
    // Spellings of NaN / infinity by various exporters: nan, -nan(ind), inf, 1.#INF, 1.#QNAN.
    for (const char* q = start; q != end; ++q) {
      char c = static_cast<char>(std::tolower(static_cast<unsigned char>(*q)));
      if (c == 'n' || c == 'i' || c == '#') {
        std::string lower;
        for (const char* r = start; r != end; ++r)
          lower += static_cast<char>(std::tolower(static_cast<unsigned char>(*r)));
        if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos)
          return NumberResult::kNotFinite;
        break;
      }
    }
    return NumberResult::kNotNumber;
  }
  if (p != end && (*p == 'e' || *p == 'E')) {
    ++p;
    bool expNegative = false;
    if (p != end && (*p == '+' || *p == '-')) expNegative = *p++ == '-';
    if (p == end || *p < '0' || *p > '9') return NumberResult::kNotNumber;
    int e = 0;
    while (p != end && *p >= '0' && *p <= '9') {
      if (e < 100000) e = e * 10 + (*p - '0');
      ++p;
    }
    exponent += expNegative ? -e : e;
  }
  if (p != end) {
    // "1.#INF" and "1.#IND" (MSVC) are not numbers we can use.
    if (*p == '#') return NumberResult::kNotFinite;
    return NumberResult::kNotNumber;
  }
  double value = static_cast<double>(mantissa);
  if (mantissa != 0) {
    // 19 digits and |exponent| <= 400 cover every double; beyond, the value is 0 or infinite.
    if (exponent > 400) return NumberResult::kNotFinite;
    if (exponent < -400) exponent = -400;
    int e = exponent;
    for (; e > 22; e -= 22) value *= 1e22;
    for (; e < -22; e += 22) value /= 1e22;
    value = e >= 0 ? value * kPow10[e] : value / kPow10[-e];
  }
  if (!std::isfinite(value)) return NumberResult::kNotFinite;
  *out = negative ? -value : value;
  return NumberResult::kOk;
}

std::string Quoted(const Token& t) {
  std::string s;
  for (const char* p = t.begin; p != t.end && s.size() < 40; ++p)
    s += (static_cast<unsigned char>(*p) >= 32 && static_cast<unsigned char>(*p) < 127) ? *p : '?';
  if (t.size() > 40) s += "...";
  return "'" + s + "'";
}

struct BvhJoint {
  std::string name;
  int parent = -1;
  int line = 0;
  bool endSite = false;
  bool hasOffset = false;
  bool hasChannels = false;
  bool hasChildren = false;
  glm::dvec3 offset{0.0};
  int channelStart = 0;
  int channelCount = 0;
  Channel channels[6] = {};
  int positionIndex[3] = {-1, -1, -1};  // channel slot of X/Y/Z position, -1 if absent
  int rotationCount = 0;
};

struct ParsedBvh {
  std::vector<BvhJoint> joints;
  int channelTotal = 0;
  int frames = 0;
  double frameTime = 0.0;
  std::vector<float> values;  // frames x channelTotal
};

class Parser {
 public:
  Parser(const char* begin, const char* end, const LoadOptions& options)
      : tok_(begin, end), options_(options) {
    where_ = options.name.empty() ? std::string("BVH") : options.name;
  }

  Status Parse(ParsedBvh* out) {
    EGOMAP_RETURN_IF_ERROR(ParseHierarchy(out));
    return ParseMotion(out);
  }

 private:
  Status Error(int line, const std::string& message) const {
    return Status::Error(where_ + " line " + std::to_string(line) + ": " + message);
  }

  Status ReadNumber(const Token& t, const char* what, double* value) const {
    if (t.eof()) return Error(t.line, std::string("unexpected end of file, expected ") + what);
    switch (ParseNumber(t.begin, t.end, value)) {
      case NumberResult::kOk:
        return Status::Ok();
      case NumberResult::kNotFinite:
        return Error(t.line, std::string(what) + " " + Quoted(t) + " is not a finite number");
      case NumberResult::kNotNumber:
        break;
    }
    return Error(t.line, std::string("expected ") + what + ", got " + Quoted(t));
  }

  // A non-negative integer token (channel count, frame count).
  Status ReadCount(const Token& t, const char* what, int64_t limit, int64_t* value) const {
    if (t.eof()) return Error(t.line, std::string("unexpected end of file, expected ") + what);
    int64_t v = 0;
    if (t.size() == 0) return Error(t.line, std::string("expected ") + what);
    for (const char* p = t.begin; p != t.end; ++p) {
      if (*p < '0' || *p > '9')
        return Error(t.line, std::string("expected ") + what + " (a non-negative integer), got " +
                                 Quoted(t));
      if (v <= limit) v = v * 10 + (*p - '0');
    }
    *value = v;
    return Status::Ok();
  }

  // The joint name: the rest of the line up to '{' (names may contain spaces).
  Status ReadName(const Token& keyword, std::string* name) {
    name->clear();
    for (Token t = tok_.Peek(); !t.eof() && t.line == keyword.line && !t.Is("{") && !t.Is("}");
         t = tok_.Peek()) {
      tok_.Next();
      if (!name->empty()) *name += ' ';
      name->append(t.begin, t.end);
    }
    if (name->empty()) return Error(keyword.line, keyword.Text() + " without a name");
    return Status::Ok();
  }

  Status ExpectOpenBrace(const std::string& what) {
    Token t = tok_.Next();
    if (t.eof()) return Error(t.line, "unexpected end of file, expected '{' after " + what);
    if (!t.Is("{")) return Error(t.line, "expected '{' after " + what + ", got " + Quoted(t));
    return Status::Ok();
  }

  Status OpenJoint(ParsedBvh* out, const Token& at, std::string name, bool endSite) {
    if (static_cast<int>(stack_.size()) >= kMaxBvhDepth)
      return Error(at.line,
                   "joints nested deeper than " + std::to_string(kMaxBvhDepth) + " levels");
    if (static_cast<int>(out->joints.size()) >= options_.limits.maxJoints)
      return Error(at.line, "more than " + std::to_string(options_.limits.maxJoints) +
                                " joints (LoadLimits::maxJoints)");
    BvhJoint joint;
    joint.name = std::move(name);
    joint.parent = stack_.empty() ? -1 : stack_.back();
    joint.line = at.line;
    joint.endSite = endSite;
    joint.channelStart = out->channelTotal;
    if (joint.parent >= 0) out->joints[joint.parent].hasChildren = true;
    out->joints.push_back(std::move(joint));
    stack_.push_back(static_cast<int>(out->joints.size()) - 1);
    return Status::Ok();
  }

  // ROOT or JOINT: the name, the brace, the joint opened below the current one.
  Status ParseJoint(ParsedBvh* out, const Token& t) {
    bool isRoot = t.Is("ROOT");
    if (isRoot && !stack_.empty())
      return Error(t.line, "ROOT inside joint '" + out->joints[stack_.back()].name + "'");
    if (!isRoot && stack_.empty()) return Error(t.line, "JOINT outside a ROOT block");
    if (!stack_.empty()) {
      const BvhJoint& parent = out->joints[stack_.back()];
      if (parent.endSite) return Error(t.line, "JOINT inside an End Site");
      if (!parent.hasChannels)
        return Error(t.line, "joint '" + parent.name + "' (line " + std::to_string(parent.line) +
                                 ") has no CHANNELS before its child joints");
    }
    std::string name;
    EGOMAP_RETURN_IF_ERROR(ReadName(t, &name));
    EGOMAP_RETURN_IF_ERROR(ExpectOpenBrace(t.Text() + " " + name));
    return OpenJoint(out, t, std::move(name), false);
  }

  Status ParseEndSite(ParsedBvh* out, const Token& t) {
    Token site = tok_.Next();
    if (!site.Is("Site")) return Error(t.line, "expected 'End Site', got 'End' " + Quoted(site));
    if (stack_.empty()) return Error(t.line, "End Site outside a ROOT block");
    BvhJoint& parent = out->joints[stack_.back()];
    if (parent.endSite) return Error(t.line, "End Site inside an End Site");
    if (!parent.hasChannels)
      return Error(t.line, "joint '" + parent.name + "' (line " + std::to_string(parent.line) +
                               ") has no CHANNELS before its End Site");
    // End Sites become joints "<parent>_end" so the direction of end bones is known.
    std::string name = parent.name + "_end";
    int siblings = 0;
    for (const BvhJoint& j : out->joints)
      if (j.endSite && j.parent == stack_.back()) ++siblings;
    if (siblings > 0) name += std::to_string(siblings + 1);
    EGOMAP_RETURN_IF_ERROR(ExpectOpenBrace("End Site"));
    return OpenJoint(out, t, std::move(name), true);
  }

  Status ParseOffset(ParsedBvh* out, const Token& t) {
    if (stack_.empty()) return Error(t.line, "OFFSET outside a joint");
    BvhJoint& joint = out->joints[stack_.back()];
    if (joint.hasOffset) return Error(t.line, "second OFFSET in '" + joint.name + "'");
    for (int k = 0; k < 3; ++k)
      EGOMAP_RETURN_IF_ERROR(ReadNumber(tok_.Next(), "an OFFSET value", &joint.offset[k]));
    joint.hasOffset = true;
    return Status::Ok();
  }

  Status ParseChannels(ParsedBvh* out, const Token& t) {
    if (stack_.empty()) return Error(t.line, "CHANNELS outside a joint");
    BvhJoint& joint = out->joints[stack_.back()];
    if (joint.endSite) return Error(t.line, "CHANNELS in an End Site");
    if (joint.hasChannels) return Error(t.line, "second CHANNELS in '" + joint.name + "'");
    if (joint.hasChildren)
      return Error(t.line, "CHANNELS of '" + joint.name + "' after its child joints");
    int64_t count = 0;
    EGOMAP_RETURN_IF_ERROR(ReadCount(tok_.Next(), "the channel count", 100, &count));
    if (count > 6)
      return Error(t.line, "CHANNELS " + std::to_string(count) + " in '" + joint.name +
                               "': at most 6 channels per joint");
    joint.channelStart = out->channelTotal;
    for (int k = 0; k < count; ++k) {
      Token c = tok_.Next();
      Channel channel;
      if (c.Is("Xposition"))
        channel = kXposition;
      else if (c.Is("Yposition"))
        channel = kYposition;
      else if (c.Is("Zposition"))
        channel = kZposition;
      else if (c.Is("Xrotation"))
        channel = kXrotation;
      else if (c.Is("Yrotation"))
        channel = kYrotation;
      else if (c.Is("Zrotation"))
        channel = kZrotation;
      else
        return Error(c.line, "CHANNELS " + std::to_string(count) + " of '" + joint.name +
                                 "': channel " + std::to_string(k + 1) + " is " +
                                 (c.eof() ? std::string("missing (end of file)") : Quoted(c)) +
                                 ", not one of Xposition..Zrotation");
      for (int m = 0; m < k; ++m)
        if (joint.channels[m] == channel)
          return Error(c.line, "channel " + c.Text() + " twice in '" + joint.name + "'");
      joint.channels[k] = channel;
      if (channel <= kZposition)
        joint.positionIndex[channel] = k;
      else
        ++joint.rotationCount;
    }
    joint.channelCount = static_cast<int>(count);
    joint.hasChannels = true;
    out->channelTotal += joint.channelCount;
    return Status::Ok();
  }

  Status CloseJoint(ParsedBvh* out, const Token& t) {
    if (stack_.empty()) return Error(t.line, "'}' without a matching '{'");
    const BvhJoint& joint = out->joints[stack_.back()];
    if (!joint.hasOffset)
      return Error(t.line, "'" + joint.name + "' (line " + std::to_string(joint.line) +
                               ") has no OFFSET");
    if (!joint.endSite && !joint.hasChannels)
      return Error(t.line, "joint '" + joint.name + "' (line " + std::to_string(joint.line) +
                               ") has no CHANNELS");
    stack_.pop_back();
    return Status::Ok();
  }

  // The HIERARCHY section, keyword by keyword, up to MOTION.
  Status ParseHierarchy(ParsedBvh* out) {
    Token first = tok_.Next();
    if (first.eof()) return Error(first.line, "empty file, expected HIERARCHY");
    if (!first.Is("HIERARCHY"))
      return Error(first.line,
                   "expected HIERARCHY at the start of a BVH file, got " + Quoted(first));
    for (;;) {
      Token t = tok_.Next();
      if (t.eof()) {
        if (!stack_.empty()) {
          const BvhJoint& open = out->joints[stack_.back()];
          return Error(t.line, "unexpected end of file: '" + open.name + "' opened at line " +
                                   std::to_string(open.line) + " is not closed");
        }
        return Error(t.line, "unexpected end of file, expected MOTION");
      }
      if (t.Is("ROOT") || t.Is("JOINT")) {
        EGOMAP_RETURN_IF_ERROR(ParseJoint(out, t));
      } else if (t.Is("End")) {
        EGOMAP_RETURN_IF_ERROR(ParseEndSite(out, t));
      } else if (t.Is("OFFSET")) {
        EGOMAP_RETURN_IF_ERROR(ParseOffset(out, t));
      } else if (t.Is("CHANNELS")) {
        EGOMAP_RETURN_IF_ERROR(ParseChannels(out, t));
      } else if (t.Is("}")) {
        EGOMAP_RETURN_IF_ERROR(CloseJoint(out, t));
      } else if (t.Is("MOTION")) {
        if (!stack_.empty()) {
          const BvhJoint& open = out->joints[stack_.back()];
          return Error(t.line, "MOTION before the closing '}' of '" + open.name +
                                   "' opened at line " + std::to_string(open.line));
        }
        if (out->joints.empty()) return Error(t.line, "MOTION before any ROOT");
        return Status::Ok();
      } else {
        return Error(t.line, "unexpected " + Quoted(t) + " in HIERARCHY");
      }
    }
  }

  // "Frames:" and "Time:" may be glued to their value ("Frames:948") or split ("Frames :").
  Status ReadLabelledValue(const char* label, Token* value) {
    Token t = tok_.Next();
    size_t n = std::strlen(label);
    std::string expected = std::string("'") + label + ":'";
    if (t.size() < n || !Token{t.begin, t.begin + n, t.line}.Is(label))
      return Error(t.line, "expected " + expected + ", got " +
                               (t.eof() ? std::string("end of file") : Quoted(t)));
    if (t.size() == n) {
      Token colon = tok_.Next();
      if (!colon.Is(":")) return Error(t.line, "expected " + expected + ", got " + Quoted(t));
      *value = tok_.Next();
    } else if (t.begin[n] != ':') {
      return Error(t.line, "expected " + expected + ", got " + Quoted(t));
    } else if (t.size() == n + 1) {
      *value = tok_.Next();
    } else {
      *value = Token{t.begin + n + 1, t.end, t.line};
    }
    if (value->eof()) return Error(t.line, std::string("unexpected end of file after ") + expected);
    return Status::Ok();
  }

  Status ParseMotion(ParsedBvh* out) {
    Token framesToken;
    EGOMAP_RETURN_IF_ERROR(ReadLabelledValue("Frames", &framesToken));
    int64_t frames = 0;
    const int64_t maxFrames = options_.limits.maxFrames;
    EGOMAP_RETURN_IF_ERROR(ReadCount(framesToken, "the frame count", maxFrames, &frames));
    if (frames > maxFrames)
      return Error(framesToken.line, "Frames: " + framesToken.Text() + " exceeds the limit of " +
                                         std::to_string(maxFrames) +
                                         " frames (LoadLimits::maxFrames)");
    Token frameWord = tok_.Next();
    if (!frameWord.Is("Frame"))
      return Error(frameWord.line,
                   "expected 'Frame Time:', got " +
                       (frameWord.eof() ? std::string("end of file") : Quoted(frameWord)));
    Token timeToken;
    EGOMAP_RETURN_IF_ERROR(ReadLabelledValue("Time", &timeToken));
    double frameTime = 0.0;
    EGOMAP_RETURN_IF_ERROR(ReadNumber(timeToken, "the Frame Time", &frameTime));
    if (!(frameTime > 0.0))
      return Error(timeToken.line, "Frame Time must be positive, got " + timeToken.Text());
    out->frames = static_cast<int>(frames);
    out->frameTime = frameTime;

    // Rows are lines. Reserve no more than the remaining bytes can hold (a value takes at least
    // two bytes), so a huge "Frames:" over a short file allocates nothing big.
    const size_t channels = static_cast<size_t>(out->channelTotal);
    const size_t wanted = static_cast<size_t>(frames) * channels;
    out->values.reserve(std::min(wanted, tok_.remaining() / 2 + channels));
    int rows = 0;
    int lastLine = timeToken.line;
    Token t = tok_.Next();
    while (!t.eof()) {
      const int line = t.line;
      if (rows == frames)
        return Error(line, "more frame rows than 'Frames: " + std::to_string(frames) + "'");
      size_t count = 0;
      while (!t.eof() && t.line == line) {
        double v = 0.0;
        NumberResult r = ParseNumber(t.begin, t.end, &v);
        if (r == NumberResult::kNotFinite)
          return Error(line, "frame " + std::to_string(rows) + ": value " + Quoted(t) +
                                 " is not a finite number");
        if (r == NumberResult::kNotNumber)
          return Error(line,
                       "frame " + std::to_string(rows) + ": " + Quoted(t) + " is not a number");
        if (count < channels) out->values.push_back(static_cast<float>(v));
        ++count;
        t = tok_.Next();
      }
      if (count != channels)
        return Error(line, "frame " + std::to_string(rows) + " has " + std::to_string(count) +
                               " values, the CHANNELS declare " + std::to_string(channels));
      ++rows;
      lastLine = line;
    }
    if (rows < frames && channels > 0)
      return Error(lastLine, "the file ends after " + std::to_string(rows) + " of the " +
                                 std::to_string(frames) +
                                 " frame rows of 'Frames: " + std::to_string(frames) + "'");
    if (channels == 0) out->values.clear();
    return Status::Ok();
  }

  Tokenizer tok_;
  const LoadOptions& options_;
  std::string where_;
  std::vector<int> stack_;  // open joints, innermost last
};

// ---------------------------------------------------------------------------------------------
// Conventions.

std::string Lower(const std::string& s) {
  std::string r = s;
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}
bool Has(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }

bool IsUpperArmName(const std::string& n) {
  if (Has(n, "twist") || Has(n, "roll") || Has(n, "armature") || Has(n, "_end")) return false;
  if (Has(n, "upperarm") || Has(n, "uparm")) return true;
  return Has(n, "arm") && !Has(n, "fore") && !Has(n, "lower") && !Has(n, "loarm");
}
bool IsLowerArmName(const std::string& n) {
  return Has(n, "forearm") || Has(n, "lowerarm") || Has(n, "loarm") || Has(n, "elbow");
}
bool IsUpperLegName(const std::string& n) {
  if (Has(n, "twist") || Has(n, "roll") || Has(n, "_end")) return false;
  return Has(n, "upleg") || Has(n, "upperleg") || Has(n, "thigh") || Has(n, "femur");
}
bool IsLowerLegName(const std::string& n) {
  if (Has(n, "twist") || Has(n, "roll")) return false;
  if (Has(n, "calf") || Has(n, "shin") || Has(n, "knee") || Has(n, "lowerleg") || Has(n, "loleg"))
    return true;
  return Has(n, "leg") && !Has(n, "up");
}

enum class PoseKind { kTPose, kNotTPose, kUnknown };

bool IsFootName(const std::string& n) {
  return Has(n, "foot") || Has(n, "ankle") || Has(n, "tarsal");
}

// The bones of the T-pose test, found by name in the rest pose's world positions.
struct RestBones {
  const std::vector<std::string>& lowerNames;
  const std::vector<std::vector<int>>& children;
  const std::vector<glm::vec3>& world;
  std::vector<int> queue;

  // The nearest descendant (breadth first, 4 levels) named like the next limb segment, else the
  // first child away from the joint; -1 when the bone has no length.
  int BoneEnd(int j, bool (*isNext)(const std::string&)) {
    queue.assign(1, j);
    for (size_t head = 0, level = 0; head < queue.size() && level < 4; ++level) {
      size_t levelEnd = queue.size();
      for (; head < levelEnd; ++head)
        for (int c : children[queue[head]]) {
          if (isNext(lowerNames[c])) return c;
          queue.push_back(c);
        }
    }
    for (int c : children[j])
      if (glm::length(world[c] - world[j]) > 1e-6f) return c;
    return -1;
  }
  bool Direction(int from, int to, glm::vec3* d) const {
    if (from < 0 || to < 0) return false;
    glm::vec3 v = world[to] - world[from];
    float len = glm::length(v);
    if (len < 1e-6f) return false;
    *d = v / len;
    return true;
  }
};

// The first head joint (not an end site) is above the root.
bool HeadAboveRoot(const Skeleton& skeleton, const std::vector<std::string>& lowerNames,
                   const std::vector<glm::vec3>& world) {
  const int root = 0;
  for (int j = 0; j < skeleton.jointCount(); ++j) {
    if (!Has(lowerNames[j], "head") || Has(lowerNames[j], "_end")) continue;
    glm::vec3 up = world[j] - world[root];
    return !(up.y < 0.5f * glm::length(up));
  }
  return true;
}

// The T-pose test of docs/io-bvh.md: upper arms within 30 degrees of the shoulder line (so
// horizontal and sideways), thighs and shins within ~37 degrees of straight down, the head above
// the root. Limbs are found by name; kUnknown when no arm or no leg is recognised.
PoseKind ClassifyPose(const Skeleton& skeleton, const std::vector<std::string>& lowerNames,
                      const std::vector<std::vector<int>>& children,
                      const std::vector<glm::vec3>& world, std::string* why) {
  const int n = skeleton.jointCount();
  RestBones bones{lowerNames, children, world, {}};
  std::vector<int> armJoints;
  std::vector<glm::vec3> armDirections;
  int legs = 0;
  for (int j = 0; j < n; ++j) {
    const std::string& name = lowerNames[j];
    const int p = skeleton.parents[j];
    const bool arm = IsUpperArmName(name) && !(p >= 0 && IsUpperArmName(lowerNames[p]));
    const bool leg = IsUpperLegName(name) && !(p >= 0 && IsUpperLegName(lowerNames[p]));
    glm::vec3 d;
    if (arm) {
      if (!bones.Direction(j, bones.BoneEnd(j, IsLowerArmName), &d)) continue;
      if (std::fabs(d.y) > 0.5f) {
        *why = "'" + skeleton.names[j] + "' is not horizontal";
        return PoseKind::kNotTPose;
      }
      armJoints.push_back(j);
      armDirections.push_back(d);
    } else if (leg) {
      const int knee = bones.BoneEnd(j, IsLowerLegName);
      if (!bones.Direction(j, knee, &d)) continue;
      ++legs;
      glm::vec3 shin(0.0f, -1.0f, 0.0f);
      bones.Direction(knee, bones.BoneEnd(knee, IsFootName), &shin);
      if (d.y > -0.8f || shin.y > -0.8f) {
        *why = "'" + skeleton.names[j] + "' does not point down";
        return PoseKind::kNotTPose;
      }
    }
  }
  if (armJoints.empty() || legs == 0) {
    *why = "no arm or leg joints recognised by name";
    return PoseKind::kUnknown;
  }
  if (armJoints.size() == 2) {
    glm::vec3 shoulderLine;
    if (bones.Direction(armJoints[0], armJoints[1], &shoulderLine)) {
      for (size_t k = 0; k < 2; ++k)
        if (std::fabs(glm::dot(armDirections[k], shoulderLine)) < 0.85f) {
          *why = "'" + skeleton.names[armJoints[k]] + "' does not point sideways";
          return PoseKind::kNotTPose;
        }
    }
  }
  if (!HeadAboveRoot(skeleton, lowerNames, world)) {
    *why = "the head is not above the root";
    return PoseKind::kNotTPose;
  }
  return PoseKind::kTPose;
}

struct UnitGuess {
  const char* name;
  double metresPerUnit;
  double minHip, maxHip;  // hip height range in file units
};
// Hip heights of adults and children, 0.25 m to 3 m, expressed in each unit.
const UnitGuess kUnits[] = {
    {"m", 1.0, 0.25, 3.0},
    {"cmu", 0.0254 / 0.45, 10.0, 23.5},  // CMU ASF length unit:
                                         // 1/0.45 inch (SOURCES.md 2)
    {"inch", 0.0254, 23.5, 55.0},
    {"cm", 0.01, 55.0, 300.0},
    {"mm", 0.001, 300.0, 3000.0},
};

std::string ClipName(const std::string& fileName) {
  std::string base = fileName;
  size_t slash = base.find_last_of("/\\");
  if (slash != std::string::npos) base = base.substr(slash + 1);
  size_t dot = base.find_last_of('.');
  if (dot != std::string::npos && dot > 0) base = base.substr(0, dot);
  return base.empty() ? std::string("bvh") : base;
}

std::string FormatFloat(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

bool HasPosition(const BvhJoint& j) {
  return j.positionIndex[0] >= 0 || j.positionIndex[1] >= 0 || j.positionIndex[2] >= 0;
}

// The parsed file read as poses: channel values, local transforms in file units, and the world
// joint positions of the last pose run forward (scratch kept between calls).
struct BvhPoser {
  const ParsedBvh& bvh;
  const Skeleton& skeleton;
  std::vector<glm::mat4> globals;
  std::vector<glm::vec3> world;

  BvhPoser(const ParsedBvh& parsed, const Skeleton& joints)
      : bvh(parsed), skeleton(joints), globals(parsed.joints.size()), world(parsed.joints.size()) {}

  int JointCount() const { return static_cast<int>(bvh.joints.size()); }

  double Value(int frame, const BvhJoint& j, int slot) const {
    return static_cast<double>(
        bvh.values[static_cast<size_t>(frame) * bvh.channelTotal + j.channelStart + slot]);
  }

  // Local translation of a joint with position channels (file units), absolute or relative.
  glm::dvec3 ChannelTranslation(const BvhJoint& j, int frame, bool absolute) const {
    glm::dvec3 t = j.offset;
    for (int k = 0; k < 3; ++k) {
      if (j.positionIndex[k] < 0) continue;
      double v = Value(frame, j, j.positionIndex[k]);
      t[k] = absolute ? v : j.offset[k] + v;
    }
    return t;
  }

  // Intrinsic product in channel order: "Z X Y" is Rz * Rx * Ry (the standard BVH reading).
  glm::dquat FrameRotation(const BvhJoint& j, int frame) const {
    glm::dquat q(1.0, 0.0, 0.0, 0.0);
    for (int k = 0; k < j.channelCount; ++k) {
      Channel c = j.channels[k];
      if (c < kXrotation) continue;
      glm::dvec3 axis(c == kXrotation ? 1.0 : 0.0, c == kYrotation ? 1.0 : 0.0,
                      c == kZrotation ? 1.0 : 0.0);
      q = q * glm::angleAxis(Value(frame, j, k) * (kPi / 180.0), axis);
    }
    return q;
  }

  // Frame `frame` as local transforms in file units with the given position reading.
  void FramePose(int frame, bool absolute, std::vector<Transform>* local) const {
    const int n = JointCount();
    local->assign(n, Transform());
    for (int j = 0; j < n; ++j) {
      const BvhJoint& joint = bvh.joints[j];
      (*local)[j].translation =
          glm::vec3(HasPosition(joint) ? ChannelTranslation(joint, frame, absolute) : joint.offset);
      (*local)[j].rotation = glm::quat(FrameRotation(joint, frame));
    }
  }

  void Forward(const std::vector<Transform>& local) {
    Status s = ComputeGlobalMatrices(skeleton, local, globals);
    (void)s;  // sizes match by construction
    for (int j = 0; j < JointCount(); ++j) world[j] = PositionOf(globals[j]);
  }

  float LowestY() const {
    float y = world.empty() ? 0.0f : world[0].y;
    for (const glm::vec3& p : world) y = std::min(y, p.y);
    return y;
  }
};

// The joints as a skeleton (rest translations the OFFSETs), with each joint's children and
// lower-case name for the pose classification.
void BuildSkeleton(const ParsedBvh& bvh, Skeleton* skeleton,
                   std::vector<std::vector<int>>* children, std::vector<std::string>* lowerNames) {
  const int n = static_cast<int>(bvh.joints.size());
  children->assign(n, {});
  lowerNames->assign(n, {});
  for (int j = 0; j < n; ++j) {
    skeleton->names.push_back(bvh.joints[j].name);
    skeleton->parents.push_back(bvh.joints[j].parent);
    skeleton->sourceIndex.push_back(j);
    Transform t;
    t.translation = glm::vec3(bvh.joints[j].offset);
    skeleton->restLocal.push_back(t);
    if (bvh.joints[j].parent >= 0) (*children)[bvh.joints[j].parent].push_back(j);
    (*lowerNames)[j] = Lower(bvh.joints[j].name);
  }
}

// 1. Root position mode (SOURCES.md section 2): absolute when the OFFSET is zero or frame 0
// sits on the OFFSET; relative when the channels are small next to the OFFSET; otherwise the
// reading that puts frame 0's lowest joint nearer y = 0. True: absolute.
bool RootPositionsAreAbsolute(BvhPoser* poser, const LoadOptions& options,
                              std::vector<std::string>* warnings) {
  if (options.bvhRootMode != 0) return options.bvhRootMode == 1;
  const ParsedBvh& bvh = poser->bvh;
  if (bvh.frames <= 0) return true;
  std::vector<Transform> pose;
  for (int j = 0; j < poser->JointCount(); ++j) {
    const BvhJoint& root = bvh.joints[j];
    if (root.parent >= 0 || !HasPosition(root)) continue;
    const double offsetLength = glm::length(root.offset);
    if (offsetLength < 1e-4) return true;
    const glm::dvec3 asAbsolute = poser->ChannelTranslation(root, 0, true);
    const glm::dvec3 asRelative = poser->ChannelTranslation(root, 0, false);
    if (glm::length(asAbsolute - root.offset) <= 0.1 * offsetLength) return true;
    if (glm::length(asRelative - root.offset) <= 0.1 * offsetLength) return false;
    poser->FramePose(0, true, &pose);
    poser->Forward(pose);
    const float lowAbsolute = std::fabs(poser->LowestY());
    poser->FramePose(0, false, &pose);
    poser->Forward(pose);
    const float lowRelative = std::fabs(poser->LowestY());
    const bool absolute = lowAbsolute <= lowRelative;
    warnings->push_back("root position mode guessed from the floor height: " +
                        std::string(absolute ? "absolute" : "relative to the OFFSET"));
    return absolute;
  }
  return true;
}

// 2. Non-root position channels equal to the OFFSET in every frame carry nothing: dropped.
// 1 where the joint gets a translation track (the root always moves).
std::vector<char> TranslationTracks(const BvhPoser& poser, bool absolute) {
  const ParsedBvh& bvh = poser.bvh;
  const int n = poser.JointCount();
  std::vector<char> translationTrack(n, 0);
  for (int j = 0; j < n; ++j) {
    const BvhJoint& joint = bvh.joints[j];
    if (joint.parent < 0) {
      translationTrack[j] = 1;
      continue;
    }
    if (!HasPosition(joint)) continue;
    const double tolerance = 1e-4 + 1e-5 * glm::length(joint.offset);
    for (int f = 0; f < bvh.frames && !translationTrack[j]; ++f)
      if (glm::length(poser.ChannelTranslation(joint, f, absolute) - joint.offset) > tolerance)
        translationTrack[j] = 1;
  }
  return translationTrack;
}

// The two candidate rest poses (file units) and which one is the rest.
struct RestChoice {
  std::vector<Transform> zeroPose, firstPose;
  PoseKind zeroKind = PoseKind::kUnknown;
  bool restIsFirst = false;
};

// 3. Rest pose (docs/io-bvh.md): the zero-rotation pose if it is a T-pose, else frame 0 if it
// is one, else frame 0 with a warning (CC3). Root translation is decided after the units.
RestChoice ChooseRestPose(BvhPoser* poser, const LoadOptions& options, bool absolute,
                          const std::vector<char>& translationTrack,
                          const std::vector<std::vector<int>>& children,
                          const std::vector<std::string>& lowerNames,
                          std::vector<std::string>* warnings) {
  const ParsedBvh& bvh = poser->bvh;
  const int n = poser->JointCount();
  const int frames = bvh.frames;
  RestChoice choice;
  choice.zeroPose.resize(n);
  for (int j = 0; j < n; ++j) {
    choice.zeroPose[j].translation = glm::vec3(bvh.joints[j].offset);
    if (bvh.joints[j].parent < 0 && frames > 0 && HasPosition(bvh.joints[j]))
      choice.zeroPose[j].translation =
          glm::vec3(poser->ChannelTranslation(bvh.joints[j], 0, absolute));
  }
  if (frames > 0) {
    poser->FramePose(0, absolute, &choice.firstPose);
    for (int j = 0; j < n; ++j)
      if (!translationTrack[j]) choice.firstPose[j].translation = glm::vec3(bvh.joints[j].offset);
  }
  std::string zeroWhy, firstWhy;
  poser->Forward(choice.zeroPose);
  const PoseKind zeroKind =
      ClassifyPose(poser->skeleton, lowerNames, children, poser->world, &zeroWhy);
  PoseKind firstKind = PoseKind::kUnknown;
  if (frames > 0) {
    poser->Forward(choice.firstPose);
    firstKind = ClassifyPose(poser->skeleton, lowerNames, children, poser->world, &firstWhy);
  }
  choice.zeroKind = zeroKind;
  switch (options.bvhRestPose) {
    case BvhRestPose::kZeroRotation:
      break;
    case BvhRestPose::kFirstFrame:
      choice.restIsFirst = frames > 0;
      if (frames == 0) warnings->push_back("no frames: the rest pose is the zero-rotation pose");
      break;
    case BvhRestPose::kAuto:
      if (zeroKind == PoseKind::kTPose) break;
      if (frames > 0 && firstKind == PoseKind::kTPose) {
        choice.restIsFirst = true;
      } else if (zeroKind == PoseKind::kUnknown && firstKind == PoseKind::kUnknown) {
        warnings->push_back("rest pose: " + zeroWhy + "; the zero-rotation pose is the rest");
      } else if (frames > 0) {
        choice.restIsFirst = true;
        warnings->push_back("rest pose is frame 0, which is not a T-pose (" + firstWhy +
                            "); the zero-rotation pose is not one either (" + zeroWhy + ")");
      } else {
        warnings->push_back("rest pose is the zero-rotation pose, which is not a T-pose (" +
                            zeroWhy + ")");
      }
      break;
  }
  return choice;
}

// 4. Units from the hip height above the lowest joint in a standing pose (a T-pose found
// above, else frame 0): see the ranges of kUnits. Returns the metres per file unit applied;
// `units` gets its name.
double ChooseUnits(BvhPoser* poser, const LoadOptions& options, const RestChoice& rest,
                   const std::vector<std::vector<int>>& children, std::string* units,
                   std::vector<std::string>* warnings) {
  if (options.bvhUnitScale > 0.0f) {
    const double unitScale = options.bvhUnitScale;
    *units = "custom";
    for (const UnitGuess& u : kUnits)
      if (std::fabs(u.metresPerUnit - unitScale) <= 1e-6 * u.metresPerUnit) *units = u.name;
    return unitScale;
  }
  const int n = poser->JointCount();
  const std::vector<Transform>& standing =
      rest.zeroKind == PoseKind::kTPose || poser->bvh.frames == 0 ? rest.zeroPose : rest.firstPose;
  poser->Forward(standing);
  // The hip joint: the first joint below the root where the skeleton branches.
  int hip = 0;
  while (hip < n && children[hip].size() == 1) hip = children[hip][0];
  if (hip >= n) hip = 0;
  const double hipHeight = static_cast<double>(poser->world[hip].y) - poser->LowestY();
  const UnitGuess* best = nullptr;
  double bestDistance = 1e30;
  for (const UnitGuess& u : kUnits) {
    double d = hipHeight <= 0.0        ? 1e30
               : hipHeight < u.minHip  ? std::log(u.minHip / hipHeight)
               : hipHeight >= u.maxHip ? std::log(hipHeight / u.maxHip)
                                       : 0.0;
    if (d < bestDistance) {
      bestDistance = d;
      best = &u;
    }
  }
  if (best == nullptr) {
    best = &kUnits[3];
    warnings->push_back("units: no hip height to measure; assuming centimetres");
  } else if (bestDistance > 0.0) {
    warnings->push_back("units: hip height " + FormatFloat(hipHeight) +
                        " units is outside every known range; assuming " + best->name);
  }
  *units = best->name;
  // The float reported in Asset::unitScale is the one applied, so writers can invert it.
  return static_cast<double>(static_cast<float>(best->metresPerUnit));
}

// 5. Tracks in metres; quaternions kept in one hemisphere so LINEAR keys take the short way.
AnimationClip BuildClip(const BvhPoser& poser, const LoadOptions& options, bool absolute,
                        const std::vector<char>& translationTrack, double unitScale) {
  const ParsedBvh& bvh = poser.bvh;
  const int frames = bvh.frames;
  AnimationClip clip;
  clip.name = ClipName(options.name);
  double fps = 1.0 / bvh.frameTime;
  const double rounded = std::round(fps);
  if (rounded >= 1.0 && std::fabs(fps - rounded) <= 1e-4 * fps) fps = rounded;
  clip.frameRate = static_cast<float>(fps);
  clip.duration = frames > 1 ? static_cast<float>((frames - 1) / fps) : 0.0f;
  if (frames <= 0) return clip;
  std::vector<float> times(frames);
  for (int f = 0; f < frames; ++f) times[f] = static_cast<float>(f / fps);
  for (int j = 0; j < poser.JointCount(); ++j) {
    const BvhJoint& joint = bvh.joints[j];
    if (joint.endSite) continue;
    if (translationTrack[j]) {
      Track track;
      track.joint = j;
      track.path = TrackPath::kTranslation;
      track.times = times;
      track.values.resize(frames);
      for (int f = 0; f < frames; ++f) {
        glm::dvec3 t =
            HasPosition(joint) ? poser.ChannelTranslation(joint, f, absolute) : joint.offset;
        track.values[f] = glm::vec4(glm::vec3(t * unitScale), 0.0f);
      }
      clip.tracks.push_back(std::move(track));
    }
    if (joint.rotationCount > 0) {
      Track track;
      track.joint = j;
      track.path = TrackPath::kRotation;
      track.times = times;
      track.values.resize(frames);
      glm::quat previous(1.0f, 0.0f, 0.0f, 0.0f);
      for (int f = 0; f < frames; ++f) {
        glm::quat q =
            SameHemisphere(glm::normalize(glm::quat(poser.FrameRotation(joint, f))), previous);
        previous = q;
        track.values[f] = glm::vec4(q.x, q.y, q.z, q.w);
      }
      clip.tracks.push_back(std::move(track));
    }
  }
  return clip;
}

// 6. Floor (docs/io-bvh.md): frame 0's lowest joint at y = 0 (a constant shift of the root
// track); the rest pose gets its own shift so it stands on the floor too. Returns the rest in
// metres.
std::vector<Transform> PlaceOnFloor(BvhPoser* poser, RestChoice* choice, float scale,
                                    AnimationClip* clip) {
  const ParsedBvh& bvh = poser->bvh;
  const int n = poser->JointCount();
  std::vector<Transform> rest = choice->restIsFirst ? choice->firstPose : choice->zeroPose;
  for (Transform& t : rest) t.translation *= scale;
  if (bvh.frames > 0) {
    std::vector<Transform>& firstPose = choice->firstPose;
    for (Transform& t : firstPose) t.translation *= scale;
    poser->Forward(firstPose);
    // Below a micrometre the file already stands on the floor: keep its numbers exact.
    float shift = -poser->LowestY();
    if (std::fabs(shift) < 1e-6f) shift = 0.0f;
    for (Track& track : clip->tracks)
      if (track.path == TrackPath::kTranslation && bvh.joints[track.joint].parent < 0)
        for (glm::vec4& v : track.values) v.y += shift;
    for (int j = 0; j < n; ++j)
      if (bvh.joints[j].parent < 0)
        rest[j].translation = firstPose[j].translation + glm::vec3(0, shift, 0);
  }
  poser->Forward(rest);
  float restShift = -poser->LowestY();
  if (std::fabs(restShift) < 1e-6f) restShift = 0.0f;
  for (int j = 0; j < n; ++j)
    if (bvh.joints[j].parent < 0) rest[j].translation.y += restShift;
  for (int j = 0; j < n; ++j) rest[j].rotation = glm::normalize(rest[j].rotation);
  return rest;
}

}  // namespace

Expected<Asset> LoadBvh(Span<const uint8_t> bytes, const LoadOptions& options) {
  const std::string where = options.name.empty() ? std::string("BVH") : options.name;
  if (bytes.size() > options.limits.maxBytes)
    return Status::Error(where + ": " + std::to_string(bytes.size()) +
                         " bytes exceed the limit of " + std::to_string(options.limits.maxBytes) +
                         " (LoadLimits::maxBytes)");
  if (options.bvhRootMode < 0 || options.bvhRootMode > 2)
    return Status::Error(where + ": bvhRootMode must be 0 (detect), 1 (absolute) or 2 (relative)");
  if (!std::isfinite(options.bvhUnitScale) || options.bvhUnitScale < 0.0f)
    return Status::Error(where + ": bvhUnitScale must be 0 (detect) or a positive number");

  ParsedBvh bvh;
  {
    const char* begin = reinterpret_cast<const char*>(bytes.data());
    Parser parser(begin, begin + bytes.size(), options);
    EGOMAP_RETURN_IF_ERROR(parser.Parse(&bvh));
  }
  std::vector<std::string> warnings;
  Skeleton skeleton;
  std::vector<std::vector<int>> children;
  std::vector<std::string> lowerNames;
  BuildSkeleton(bvh, &skeleton, &children, &lowerNames);
  BvhPoser poser(bvh, skeleton);

  const bool absolute = RootPositionsAreAbsolute(&poser, options, &warnings);
  const std::vector<char> translationTrack = TranslationTracks(poser, absolute);
  RestChoice rest = ChooseRestPose(&poser, options, absolute, translationTrack, children,
                                   lowerNames, &warnings);
  std::string units;
  const double unitScale = ChooseUnits(&poser, options, rest, children, &units, &warnings);
  const float scale = static_cast<float>(unitScale);
  AnimationClip clip = BuildClip(poser, options, absolute, translationTrack, unitScale);
  skeleton.restLocal = PlaceOnFloor(&poser, &rest, scale, &clip);
  EGOMAP_RETURN_IF_ERROR(skeleton.Validate());

  Asset asset;
  asset.format = Format::kBvh;
  asset.skeleton = std::move(skeleton);
  asset.bindLocal = asset.skeleton.restLocal;
  asset.clips.push_back(std::move(clip));
  asset.units = units;
  asset.unitScale = scale;
  asset.warnings = std::move(warnings);
  return asset;
}

}  // namespace egomap
