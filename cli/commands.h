// One function per egomap subcommand; each returns the process exit status.
#pragma once

namespace egomap::cli {

int RunInfo(int argc, char** argv);
int RunRetarget(int argc, char** argv);
int RunCharacter(int argc, char** argv);
int RunAssets(int argc, char** argv);
int RunCalibrate(int argc, char** argv);
int RunEval(int argc, char** argv);
int RunBatch(int argc, char** argv);
int RunSweep(int argc, char** argv);

}  // namespace egomap::cli
