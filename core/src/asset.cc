// Asset helpers: format names, clip sampling (glTF 2.0 interpolation rules), skin joint lists.
#include "egomap/asset.h"

#include <algorithm>
#include <cmath>

namespace egomap {

const char* FormatName(Format f) {
  switch (f) {
    case Format::kGltf:
      return "gltf";
    case Format::kVrm:
      return "vrm";
    case Format::kBvh:
      return "bvh";
    case Format::kVrma:
      return "vrma";
  }
  return "unknown";
}

int AnimationClip::frameCount() const {
  if (!std::isfinite(duration) || !std::isfinite(frameRate) || duration <= 0.0f ||
      frameRate <= 0.0f)
    return 1;
  // Both ends included; the small tolerance keeps (N-1) / fps from rounding up to N intervals.
  double intervals = std::ceil(static_cast<double>(duration) * frameRate - 1e-3);
  if (intervals < 0.0) intervals = 0.0;
  if (intervals > 2.0e9) intervals = 2.0e9;
  return static_cast<int>(intervals) + 1;
}

namespace {

// Spherical interpolation along the shortest arc (q and -q are the same rotation).
glm::quat SlerpShortest(const glm::quat& a, glm::quat b, float u) {
  float cosAngle = glm::dot(a, b);
  if (cosAngle < 0.0f) {
    b = -b;
    cosAngle = -cosAngle;
  }
  if (cosAngle > 0.9995f) return glm::normalize(a * (1.0f - u) + b * u);
  float angle = std::acos(std::min(cosAngle, 1.0f));
  float sinAngle = std::sin(angle);
  float wa = std::sin((1.0f - u) * angle) / sinAngle;
  float wb = std::sin(u * angle) / sinAngle;
  return glm::normalize(a * wa + b * wb);
}

// The value of a track at `time`, following glTF 2.0 Appendix C (interpolation).
glm::vec4 EvaluateTrack(const Track& track, float time) {
  const std::vector<float>& t = track.times;
  const size_t keys = t.size();
  const bool cubic = track.interpolation == Interpolation::kCubicSpline;
  auto value = [&](size_t k) { return cubic ? track.values[3 * k + 1] : track.values[k]; };
  if (keys == 1 || time <= t.front()) return value(0);
  if (time >= t.back()) return value(keys - 1);
  size_t next = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin());
  size_t prev = next - 1;
  float dt = t[next] - t[prev];
  if (track.interpolation == Interpolation::kStep || dt <= 0.0f) return value(prev);
  float u = (time - t[prev]) / dt;
  if (track.interpolation == Interpolation::kLinear) {
    if (track.path == TrackPath::kRotation) {
      const glm::vec4& a = track.values[prev];
      const glm::vec4& b = track.values[next];
      glm::quat q =
          SlerpShortest(QuatFromXyzw(a.x, a.y, a.z, a.w), QuatFromXyzw(b.x, b.y, b.z, b.w), u);
      return glm::vec4(q.x, q.y, q.z, q.w);
    }
    return track.values[prev] * (1.0f - u) + track.values[next] * u;
  }
  // Cubic Hermite spline; tangents are scaled by the key spacing (glTF 2.0 Appendix C).
  const glm::vec4& p0 = track.values[3 * prev + 1];
  const glm::vec4& m0 = track.values[3 * prev + 2] * dt;  // out-tangent of prev
  const glm::vec4& p1 = track.values[3 * next + 1];
  const glm::vec4& m1 = track.values[3 * next + 0] * dt;  // in-tangent of next
  float u2 = u * u, u3 = u2 * u;
  return (2.0f * u3 - 3.0f * u2 + 1.0f) * p0 + (u3 - 2.0f * u2 + u) * m0 +
         (-2.0f * u3 + 3.0f * u2) * p1 + (u3 - u2) * m1;
}

}  // namespace

Status SampleClip(const Skeleton& skeleton, const AnimationClip& clip, float time,
                  Span<Transform> localOut) {
  const int n = skeleton.jointCount();
  if (localOut.size() != static_cast<size_t>(n) || skeleton.restLocal.size() != localOut.size())
    return Status::Error("SampleClip: output span has " + std::to_string(localOut.size()) +
                         " transforms, the skeleton has " + std::to_string(n) + " joints");
  for (size_t i = 0; i < clip.tracks.size(); ++i) {
    const Track& track = clip.tracks[i];
    size_t perKey = track.interpolation == Interpolation::kCubicSpline ? 3 : 1;
    if (track.joint < 0 || track.joint >= n)
      return Status::Error("SampleClip: clip '" + clip.name + "' track " + std::to_string(i) +
                           " targets joint " + std::to_string(track.joint) + ", outside the " +
                           std::to_string(n) + "-joint skeleton");
    if (track.times.empty() || track.values.size() != track.times.size() * perKey)
      return Status::Error("SampleClip: clip '" + clip.name + "' track " + std::to_string(i) +
                           " has " + std::to_string(track.times.size()) + " keys and " +
                           std::to_string(track.values.size()) + " values");
  }
  if (!std::isfinite(time)) time = 0.0f;
  time = std::min(std::max(time, 0.0f), std::max(clip.duration, 0.0f));
  for (int j = 0; j < n; ++j) localOut[j] = skeleton.restLocal[j];
  for (const Track& track : clip.tracks) {
    glm::vec4 v = EvaluateTrack(track, time);
    Transform& out = localOut[track.joint];
    switch (track.path) {
      case TrackPath::kTranslation:
        out.translation = glm::vec3(v);
        break;
      case TrackPath::kScale:
        out.scale = glm::vec3(v);
        break;
      case TrackPath::kRotation: {
        glm::quat q = QuatFromXyzw(v.x, v.y, v.z, v.w);
        float len = glm::length(q);
        out.rotation = len > 1e-12f ? q / len : skeleton.restLocal[track.joint].rotation;
        break;
      }
    }
  }
  return Status::Ok();
}

std::vector<int> Asset::SkinJoints() const {
  std::vector<int> result;
  const int n = skeleton.jointCount();
  std::vector<char> seen(static_cast<size_t>(n), 0);
  for (const Skin& skin : skins) {
    for (int j : skin.joints) {
      if (j < 0 || j >= n || seen[j]) continue;
      seen[j] = 1;
      result.push_back(j);
    }
  }
  if (skins.empty()) {
    result.resize(static_cast<size_t>(n));
    for (int j = 0; j < n; ++j) result[j] = j;
  }
  return result;
}

}  // namespace egomap
