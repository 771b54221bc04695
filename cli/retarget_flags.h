// The retargeting options on the command line: one flag per entry of EGOMAP_RETARGET_OPTIONS
// (core/include/egomap/retarget_options.h) that names one, so `retarget` and `eval` take the
// same flags as the library's fields.
#pragma once
#include <string>
#include <vector>

#include "cli_util.h"
#include "egomap/retarget_options.h"

namespace egomap::cli {

// Appends the option flags: bools to `bareFlags` ("no-planes"), the others to `valueKeys`
// ("pass-step"). withMode: include --mode (eval runs both modes itself).
void AddRetargetOptionFlags(bool withMode, std::vector<std::string>* valueKeys,
                            std::vector<std::string>* bareFlags);
// Reads the flags present in `args` into `options`; a bad value gives "--pass-step must be a
// number in (0, 1], not 'x'".
Status ReadRetargetOptionFlags(const Args& args, bool withMode, RetargetOptions* options);
// One usage line per flag ("  --pass-step F   fraction of the way ... (default 0.5)").
std::string RetargetOptionUsage(bool withMode);

}  // namespace egomap::cli
