// The mesh reader helper and the library's side of it (src/geometry/mesh_reader/): the real helper
// on good and bad files, and stand-in helpers (shell scripts) that crash, hang, or reply with
// bytes the decoder must refuse.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "manipcd/core/error.h"
#include "manipcd/scene/scene.h"
#include "geometry/mesh_reader/client.h"
#include "geometry/mesh_reader/protocol.h"
#include "util/cli.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;
using namespace mesh_reader;

const fs::path kData = MANIPCD_TEST_DATA_DIR;

template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// A stand-in helper: a shell script with `body`, executable.
fs::path script(const fs::path& dir, const std::string& name, const std::string& body) {
  const fs::path p = dir / name;
  std::ofstream(p) << "#!/bin/sh\n" << body << "\n";
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

// A stand-in helper whose reply is `bytes`, whatever the file.
fs::path replying(const fs::path& dir, const std::string& name, const std::string& bytes) {
  std::ofstream(dir / (name + ".bin"), std::ios::binary) << bytes;
  return script(dir, name, "cat '" + (dir / (name + ".bin")).string() + "'");
}

RawMesh tetrahedron() {
  return {{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}};
}

const Limits kShort{2.0, 2, std::uint64_t{1} << 31};

class MeshReader : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::freshDir("mesh_reader");
    file_ = dir_ / "m.stl";
    std::ofstream(file_) << "any";
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string readWith(const fs::path& helper, const Limits& limits = kShort) {
    return errorOf([&] { (void)readIsolated(file_, "m.stl", helper, limits); });
  }
  fs::path dir_, file_;
};

TEST_F(MeshReader, RealHelperReadsAnStlAndTheLoaderJoinsItsCorners) {
  const RawMesh raw = readIsolated(kData / "robots" / "meshes" / "wedge.stl", "wedge.stl");
  EXPECT_GT(raw.triangles.size(), 0u);
  EXPECT_EQ(raw.triangles.size() % 3, 0u);
  const PolygonMesh mesh = loadMeshFile(kData / "robots" / "meshes" / "wedge.stl");
  EXPECT_EQ(mesh.vertices.size(), 6u);  // a wedge: six corners once joined across faces
  EXPECT_EQ(mesh.faces.size(), 8u);
}

TEST_F(MeshReader, ValidReplyFromAStandInIsUsed) {
  const RawMesh raw =
      readIsolated(file_, "m.stl", replying(dir_, "ok", encodeMesh(tetrahedron())), kShort);
  EXPECT_EQ(raw.xyz, tetrahedron().xyz);
  EXPECT_EQ(raw.triangles, tetrahedron().triangles);
}

// A file assimp reads as nothing at all (found by fuzz/fuzz_mesh): an empty reply decodes, and the
// loader refuses the mesh.
TEST_F(MeshReader, EmptyReplyDecodesAndTheLoaderRefusesIt) {
  const RawMesh raw = readIsolated(file_, "m.stl", replying(dir_, "empty", encodeMesh({})), kShort);
  EXPECT_TRUE(raw.xyz.empty());
  EXPECT_TRUE(raw.triangles.empty());
  ::setenv("MANIPCD_MESH_READER", (dir_ / "empty").c_str(), 1);
  const std::string e = errorOf([&] { (void)loadMeshFile(file_); });
  ::unsetenv("MANIPCD_MESH_READER");
  EXPECT_EQ(e, file_.string() + ": mesh has no triangles");
}

TEST_F(MeshReader, HelperCrashIsAnErrorNamingTheFile) {
  const std::string e = readWith(script(dir_, "crash", "kill -SEGV $$"));
  EXPECT_EQ(e.rfind("m.stl: cannot read mesh: the mesh reader crashed on this file (signal 11", 0),
            0u)
      << e;
}

TEST_F(MeshReader, HangingHelperIsKilledAtTheDeadlineAndReaped) {
  const std::string e = readWith(script(dir_, "hang", "exec sleep 600"), {0.5, 2, 1u << 31});
  EXPECT_EQ(e,
            "m.stl: cannot read mesh: the mesh reader did not finish in 0.5 s (the file is "
            "malformed or too large)");
  // Nothing left to reap: the helper was killed and waited for.
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
}

TEST_F(MeshReader, HelperThatClosesItsOutputAndHangsIsKilledToo) {
  const std::string e =
      readWith(script(dir_, "quiet", "exec >&-; exec sleep 600"), {0.5, 2, 1u << 31});
  EXPECT_NE(e.find("did not finish"), std::string::npos) << e;
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
}

TEST_F(MeshReader, FailingExitStatusIsAnError) {
  EXPECT_EQ(readWith(script(dir_, "fail", "exit 7")),
            "m.stl: cannot read mesh: the mesh reader failed (exit status 7)");
}

TEST_F(MeshReader, HelperErrorReplyIsPassedOnAsOneLine) {
  EXPECT_EQ(readWith(replying(dir_, "err", encodeError("cannot read mesh: no\nway"))),
            "m.stl: cannot read mesh: no way");
}

TEST_F(MeshReader, RepliesThatDoNotDecodeAreRefused) {
  const std::string ok = encodeMesh(tetrahedron());
  RawMesh nan = tetrahedron();
  nan.xyz[4] = std::numeric_limits<double>::quiet_NaN();
  RawMesh out_of_range = tetrahedron();
  out_of_range.triangles[5] = 4;
  RawMesh negative = tetrahedron();
  negative.triangles[0] = -1;
  std::string huge = ok;
  const std::uint64_t too_many = kMaxVertices + 1;
  std::memcpy(huge.data() + sizeof kMagic + 1, &too_many, sizeof too_many);
  const std::pair<std::string, std::string> cases[] = {
      {"", "does not start with the protocol header"},
      {"garbage that is long enough", "does not start with the protocol header"},
      {ok.substr(0, ok.size() - 1), "size does not match"},
      {ok + "x", "size does not match"},
      {ok.substr(0, 12), "truncated reply"},
      {std::string(kMagic, 8) + "Q", "unknown reply kind"},
      // A helper of another protocol version (a stale install beside a newer library).
      {"MCDMESH0" + ok.substr(8), "does not start with the protocol header (a mesh reader of "
                                  "another build?)"},
      {encodeError(std::string(kMaxMessageBytes, 'x')).substr(0, 13) + "x", "error reply of the "
                                                                             "wrong length"},
      {encodeError("x").substr(0, 11), "truncated error reply"},
      {encodeMesh(nan), "non-finite vertex"},
      {encodeMesh(out_of_range), "index out of range"},
      {encodeMesh(negative), "index out of range"},
      {huge, "more than 8388608 vertices"},
  };
  int n = 0;
  for (const auto& [bytes, expected] : cases) {
    const std::string e = readWith(replying(dir_, std::string("r") + std::to_string(n++), bytes));
    EXPECT_EQ(e.rfind("m.stl: cannot read mesh: ", 0), 0u) << e;
    EXPECT_NE(e.find(expected), std::string::npos) << "expected '" << expected << "' in " << e;
  }
}

// The parent stops reading where the header says the reply ends (or at once without a header),
// so that no helper makes it buffer more than the largest acceptable mesh.
TEST_F(MeshReader, EndlessReplyIsCutOffWhereItsHeaderEnds) {
  const Limits patient{60, 60, 1u << 31};
  std::string e = readWith(script(dir_, "zeros", "exec cat /dev/zero"), patient);
  EXPECT_NE(e.find("does not start with the protocol header"), std::string::npos) << e;
  std::ofstream(dir_ / "head.bin", std::ios::binary) << encodeMesh(tetrahedron());
  e = readWith(
      script(dir_, "long", "cat '" + (dir_ / "head.bin").string() + "'; exec cat /dev/zero"),
      patient);
  EXPECT_NE(e.find("size does not match"), std::string::npos) << e;
}

// Every way out leaves no child behind: a crash, a reply cut off while the helper still writes,
// a reply that does not decode.
TEST_F(MeshReader, NoZombieIsLeftOnAnyPath) {
  const Limits patient{60, 60, 1u << 31};
  EXPECT_NE(readWith(script(dir_, "crash", "kill -SEGV $$")), "");
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
  EXPECT_NE(readWith(script(dir_, "zeros", "exec cat /dev/zero"), patient), "");
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
  EXPECT_NE(readWith(replying(dir_, "short", "MCDMESH1M")), "");
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
  EXPECT_EQ(readIsolated(file_, "m.stl", replying(dir_, "ok", encodeMesh(tetrahedron())), kShort)
                .triangles.size(),
            12u);
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
}

// A helper path that cannot be started (the process does not even begin) is a one-line error.
TEST_F(MeshReader, HelperThatCannotBeStartedIsNamed) {
  const fs::path missing = dir_ / "nosuch-reader";
  EXPECT_EQ(readWith(missing), "m.stl: cannot read mesh: cannot start " + missing.string() +
                                   ": No such file or directory");
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
}

TEST_F(MeshReader, MissingOrNonExecutableHelperFromTheEnvironmentIsNamed) {
  ::setenv("MANIPCD_MESH_READER", (dir_ / "nosuch").c_str(), 1);
  const std::string e =
      errorOf([&] { (void)loadMeshFile(kData / "robots" / "meshes" / "wedge.stl"); });
  ::unsetenv("MANIPCD_MESH_READER");
  EXPECT_NE(e.find("wedge.stl: cannot read mesh: MANIPCD_MESH_READER=" +
                   (dir_ / "nosuch").string() + " is not an executable file"),
            std::string::npos)
      << e;
}

TEST_F(MeshReader, HelperFromTheEnvironmentThatIsADirectoryOrNotExecutableIsNamed) {
  std::ofstream(dir_ / "plain") << "#!/bin/sh\n";
  for (const fs::path& p : {dir_, dir_ / "plain"}) {
    ::setenv("MANIPCD_MESH_READER", p.c_str(), 1);
    const std::string e = errorOf([&] { (void)loadMeshFile(file_); });
    ::unsetenv("MANIPCD_MESH_READER");
    EXPECT_EQ(e, file_.string() + ": cannot read mesh: MANIPCD_MESH_READER=" + p.string() +
                     " is not an executable file");
  }
}

TEST_F(MeshReader, EnvironmentOverrideIsUsed) {
  ::setenv("MANIPCD_MESH_READER", script(dir_, "crash", "kill -SEGV $$").c_str(), 1);
  const std::string e =
      errorOf([&] { (void)loadMeshFile(kData / "robots" / "meshes" / "wedge.stl"); });
  ::unsetenv("MANIPCD_MESH_READER");
  EXPECT_NE(e.find("crashed on this file"), std::string::npos) << e;
}

TEST(MeshReaderLimits, GrowWithTheFileSize) {
  const Limits small = limitsFor(0), big = limitsFor(std::uint64_t{100} << 20);
  EXPECT_DOUBLE_EQ(small.wall_seconds, 10.0);
  EXPECT_DOUBLE_EQ(big.wall_seconds, 110.0);
  EXPECT_EQ(big.cpu_seconds, 110u);
  EXPECT_EQ(big.address_space_bytes, (std::uint64_t{2} << 30) + (std::uint64_t{3200} << 20));
}

// The library runs inside multithreaded hosts: concurrent loads each get their own helper.
TEST(MeshReaderThreads, ConcurrentLoadsAllSucceed) {
  std::vector<std::thread> threads;
  std::vector<std::size_t> faces(8, 0);
  for (std::size_t i = 0; i < faces.size(); ++i)
    threads.emplace_back([&, i] {
      faces[i] = loadMeshFile(kData / "robots" / "meshes" / "wedge.stl").faces.size();
    });
  for (std::thread& t : threads) t.join();
  for (const std::size_t f : faces) EXPECT_EQ(f, 8u);
}

}  // namespace
}  // namespace manipcd
