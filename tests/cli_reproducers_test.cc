// The bad inputs of issue 25, run through the CLI as a user would: each gives
// exit 1 with a message naming the file or the flag (or, for a file name that
// is not UTF-8, simply works): no crash, no hang, no exit 3, no 36 GB.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_runner.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

class CliReproducersTest : public ::scanplan::testing::CliTest {
 protected:
  // Quoted for the shell, bytes as they are.
  std::string Q(const fs::path& path) { return fmt::format("'{}'", path.string()); }
  void ExpectNamedFailure(const std::string& args, const std::string& named) {
    SCOPED_TRACE(args);
    const CliResult result = RunCli(args);
    EXPECT_EQ(result.exit_code, 1) << result.err;
    EXPECT_THAT(result.err, HasSubstr(named));
  }
};

// Assimp 5.2 crashed (SIGSEGV) in info, views and eval recon.
TEST_F(CliReproducersTest, AnMtlStatementBeforeNewmtl) {
  const fs::path obj =
      Write("m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
  Write("m.mtl", "map_Kd tex.png\nnewmtl a\nKd 1 1 1\n");
  const std::string named = "m.mtl:1: 'map_Kd' comes before the first 'newmtl'";
  ExpectNamedFailure("info " + Q(obj), named);
  ExpectNamedFailure(
      "views --mesh " + Q(obj) + " --camera sim640 --gsd 0.01 --out " + Q(dir_ / "v.json"), named);
  ExpectNamedFailure("eval recon --scene " + Q(obj) + " --mesh " + Q(obj), named);
}

// Exit 3 ("invalid UTF-8 byte") from the JSON writer: file names are bytes.
TEST_F(CliReproducersTest, FileNamesThatAreNotUtf8) {
  const fs::path mesh = fs::path(SCANPLAN_TEST_DATA_DIR) / "sample" / "box_textured.obj";
  const fs::path odd = dir_ / "b\xff\xfe";
  fs::create_directories(odd);
  for (const char* name : {"box_textured.obj", "box_textured.mtl", "box_texture.png"}) {
    fs::copy_file(mesh.parent_path() / name, odd / name);
  }
  const CliResult info = RunCli("info --json " + Q(odd / "box_textured.obj"));
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_THAT(info.out, HasSubstr("\"path\": \"")) << "the name, its odd bytes as U+FFFD";
  const CliResult views = RunCli(
      "views --mesh " + Q(odd / "box_textured.obj") +
      " --camera sim640 --gsd 0.005 --target all --clearance 0.5 --out " + Q(odd / "v.json"));
  EXPECT_EQ(views.exit_code, 0) << views.err;
  const CliResult plan =
      RunCli("plan --views " + Q(odd / "v.json") + " --mesh " + Q(odd / "box_textured.obj") +
             " --home 0,-10,0 --roi rect:-20,-20,20,20 --clearance 1 --out " + Q(odd / "p.json"));
  EXPECT_EQ(plan.exit_code, 0) << plan.err;
  const CliResult exported = RunCli("export --mission " + Q(odd / "p.json") +
                                    " --origin 47,8,400 --format kml --out " + Q(odd / "p.kml"));
  EXPECT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_TRUE(fs::exists(odd / "p.kml"));
  // A TSPLIB NAME that is not UTF-8, printed as JSON.
  const fs::path tsp = Write("u.tsp",
                             "NAME: \xff\xfe\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EUC_2D\n"
                             "NODE_COORD_SECTION\n1 0 0\n2 4 0\n3 0 5\nEOF\n");
  const CliResult bench = RunCli("bench tsp " + Q(tsp) + " --json");
  EXPECT_EQ(bench.exit_code, 0) << bench.err;
  EXPECT_THAT(bench.out, HasSubstr("\"length\": 15.0"));
}

// "a bug": a denormal focal length made every survey waypoint inf.
TEST_F(CliReproducersTest, ACameraNoDroneHas) {
  ExpectNamedFailure(
      "survey --roi rect:0,0,30,20 --altitude 20 --camera "
      "PINHOLE,640,480,1e-320,1e-320,320,240 --out " +
          Q(dir_ / "s.json"),
      "--camera: camera PINHOLE: focal length fx = ");
  EXPECT_FALSE(fs::exists(dir_ / "s.json"));
}

// Out of memory or hanging: sizes bounded before allocating, regular files only.
TEST_F(CliReproducersTest, HugeHeadersDevicesAndFifos) {
  const fs::path scen = Write("q.3dscen", "version 1\nbig.3dmap\n1 1 1 2 2 2 1.7 1\n");
  ExpectNamedFailure(
      "bench path " + Q(Write("big.3dmap", "voxel 1290 1290 1290\n1 1 1\n")) + " " + Q(scen),
      "big.3dmap:1: map size 1290 x 1290 x 1290");
  ExpectNamedFailure("bench tsp " + Q(Write("big.tsp", "NAME: x\nTYPE: TSP\nDIMENSION: 100000\n")),
                     "big.tsp:3: DIMENSION '100000' is not an integer in 1..10000");
  ExpectNamedFailure("bench tsp /dev/zero", "/dev/zero: is not a regular file");
  for (const char* fifo : {"f.tsp", "f.3dmap", "f.3dscen"}) {
    ASSERT_EQ(::mkfifo((dir_ / fifo).c_str(), 0600), 0);
  }
  ExpectNamedFailure("bench tsp " + Q(dir_ / "f.tsp"), "f.tsp: is not a regular file");
  ExpectNamedFailure("bench path " + Q(dir_ / "f.3dmap") + " " + Q(scen),
                     "f.3dmap: is not a regular file");
  ExpectNamedFailure(
      "bench path " + Q(Write("s.3dmap", "voxel 3 3 3\n")) + " " + Q(dir_ / "f.3dscen"),
      "f.3dscen: is not a regular file");
  // Undefined behaviour in TSPLIB's nint, then a message naming neither file nor node.
  ExpectNamedFailure("bench tsp " + Q(Write("nint.tsp",
                                            "NAME: x\nTYPE: TSP\nDIMENSION: 3\n"
                                            "EDGE_WEIGHT_TYPE: EUC_2D\n"
                                            "NODE_COORD_SECTION\n1 0 0\n"
                                            "2 4294967296 0\n3 0 5\nEOF\n")),
                     "nint.tsp:7: node 2 has the coordinate (4294967296, 0)");
}

}  // namespace
}  // namespace scanplan
