#include "egomap/clip_util.h"

namespace egomap {

Expected<AnimationClip> RemapClipByName(const Skeleton& from, const AnimationClip& clip,
                                        const Skeleton& to) {
  AnimationClip out;
  out.name = clip.name;
  out.duration = clip.duration;
  out.frameRate = clip.frameRate;
  for (const Track& t : clip.tracks) {
    if (t.joint < 0 || t.joint >= from.jointCount()) continue;
    int j = to.FindJoint(from.names[t.joint]);
    if (j < 0) continue;
    Track copy = t;
    copy.joint = j;
    out.tracks.push_back(std::move(copy));
  }
  if (out.tracks.empty() && !clip.tracks.empty())
    return Status::Error("the motion's joints have no names in common with the source character");
  return out;
}

Expected<const AnimationClip*> FindClip(const std::vector<AnimationClip>& clips,
                                        const std::string& name) {
  if (clips.empty()) return Status::Error("the file has no animation clip");
  if (name.empty()) return &clips[0];
  std::string names;
  for (const AnimationClip& c : clips) {
    if (c.name == name) return &c;
    names += (names.empty() ? "" : ", ") + c.name;
  }
  return Status::Error("no clip named '" + name + "' (clips: " + names + ")");
}

}  // namespace egomap
