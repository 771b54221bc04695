// Moving clips between skeletons that share joint names (a motion file and its character).
#pragma once
#include "egomap/asset.h"

namespace egomap {

// Re-targets the clip's tracks from `from` joints to the same-named joints of `to`. Tracks of
// joints absent from `to` are dropped. Fails when no animated joint has a match.
Expected<AnimationClip> RemapClipByName(const Skeleton& from, const AnimationClip& clip,
                                        const Skeleton& to);

// Finds a clip by name; empty name = the first clip. The message lists the available clips.
Expected<const AnimationClip*> FindClip(const std::vector<AnimationClip>& clips,
                                        const std::string& name);

}  // namespace egomap
