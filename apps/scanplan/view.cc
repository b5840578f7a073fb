// scanplan view WORK_DIR --out DIR: a static web page of a scan work folder
// (pipeline/scan_view.h for the data, viewer/ for the page): open
// DIR/index.html in a browser, from the folder or a local web server; it
// needs no network.

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "command.h"
#include "scanplan/pipeline/scan_view.h"

namespace scanplan::cli {
namespace {

namespace fs = std::filesystem;

struct ViewArgs {
  std::string work_dir;
  std::string out;
  std::string page_dir = SCANPLAN_VIEWER_DIST;  // the built page (viewer/build.mjs)
  bool no_coverage = false;
  ScanViewOptions options;
};

Status Run(const ViewArgs& args) {
  const fs::path page(args.page_dir);
  if (!fs::exists(page / "index.html") || !fs::exists(page / "viewer.js")) {
    return FailedPreconditionError(fmt::format(
        "the viewer page is not built ({} has no index.html and viewer.js); run "
        "scripts/install_deps.sh (node and the viewer's npm packages) and build again, or pass "
        "--page-dir",
        page.string()));
  }
  ScanViewOptions options = args.options;
  options.coverage = !args.no_coverage;
  const fs::path out(args.out);
  ASSIGN_OR_RETURN(const ScanViewSummary summary, WriteScanView(args.work_dir, out, options));
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(page, error)) {
    if (!entry.is_regular_file()) continue;
    fs::copy_file(entry.path(), out / entry.path().filename(), fs::copy_options::overwrite_existing,
                  error);
    if (error) {
      return FailedPreconditionError(fmt::format("cannot copy {} to {}: {}", entry.path().string(),
                                                 out.string(), error.message()));
    }
  }
  if (error) {
    return FailedPreconditionError(
        fmt::format("cannot list {}: {}", page.string(), error.message()));
  }
  std::printf(
      "%s: %d iteration(s), %d mesh(es), %d views, %d flights, %d photos; data.js %.1f MB\n",
      args.work_dir.c_str(), summary.iterations, summary.meshes, summary.views, summary.flights,
      summary.photos, summary.data_bytes / 1e6);
  for (const std::string& note : summary.notes) std::printf("note: %s\n", note.c_str());
  std::printf("open %s in a browser (no network needed)\n", (out / "index.html").string().c_str());
  return OkStatus();
}

}  // namespace

Command RegisterView(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "view",
      "Write a static web page (three.js, offline) of a scan work folder: the ground truth "
      "coloured by coverage, the preview meshes, the triangles with too little detail, the "
      "clusters, the views as frustums with their photos, the flights; per-iteration layers");
  auto args = std::make_shared<ViewArgs>();
  sub->add_option("work_dir", args->work_dir, "The scan work folder (scanplan scan --out)")
      ->required();
  sub->add_option("--out", args->out, "Folder to write the page into")->required();
  sub->add_option("--max-triangles", args->options.max_triangles,
                  "Meshes with more triangles are decimated for display")
      ->capture_default_str();
  sub->add_option("--thumbnail-width", args->options.thumbnail_width_px,
                  "Width of the photo thumbnails, pixels")
      ->capture_default_str();
  sub->add_flag("--no-coverage", args->no_coverage,
                "Show the ground truth grey instead of coloured by coverage (skips the coverage "
                "computation)");
  sub->add_option("--page-dir", args->page_dir, "The built viewer page to copy")
      ->capture_default_str();
  return {.name = "view", .app = sub, .run = [args] { return Run(*args); }};
}

}  // namespace scanplan::cli
