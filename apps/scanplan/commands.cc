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

}  // namespace scanplan::cli
