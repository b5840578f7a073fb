#include "command.h"

namespace scanplan::cli {

std::vector<Command> RegisterCommands(CLI::App& app) {
  return {
      RegisterInfo(app),  RegisterRender(app), RegisterFly(app),   RegisterSurvey(app),
      RegisterScene(app), RegisterRecon(app),  RegisterViews(app), RegisterPlan(app),
      RegisterScan(app),  RegisterBench(app),  RegisterEval(app),  RegisterExport(app),
      RegisterView(app),  RegisterNext(app),
  };
}

CLI::Option* AddColmapThreadsOption(CLI::App* sub, int* threads) {
  return sub
      ->add_option("--colmap-threads", *threads,
                   "Threads of every COLMAP step: 1 gives the same model, and every mission "
                   "after it, from the same photos every run; more (-1 = all cores) is faster on "
                   "many cores, but they then differ slightly from run to run")
      ->capture_default_str();
}

}  // namespace scanplan::cli
