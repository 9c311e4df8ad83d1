// `manipcd run` and the replay behind it: verdicts against independent computations, every output
// file present and parseable, an interrupted run leaves only complete files.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "manipcd/collision/checker.h"
#include "manipcd/geometry/polyhedron.h"
#include "manipcd/robot/kinematics.h"
#include "render/image.h"
#include "render/osmesa_renderer.h"
#include "sim/replay.h"
#include "sim/trajectory.h"
#include "util/cli.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path freshDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("manipcd_run_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<json> readJsonl(const fs::path& p) {
  std::ifstream in(p);
  std::vector<json> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(json::parse(line));
  return lines;
}

json readJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

void expectNoTemporaries(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

class ReplayOnScene : public ::testing::TestWithParam<const char*> {};

// The replay's verdicts (the exact method, the default) equal the exact method run directly and
// method 1's (the LP: another exact test of the same convex solids); method 2 (points) implies
// them, and where it misses, the penetration is shallower than the covering radius.
TEST_P(ReplayOnScene, VerdictsMatchIndependentComputation) {
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  const sim::Trajectory t = sim::loadTrajectoryCsv(*w.scene.trajectory, w.robot, false);
  const sim::Scenario world{w.scene, w.robot, std::nullopt};
  const Checker checker(world.robot, world.scene);
  sim::CheckerStepEngine engine(checker);
  sim::ReplayOptions o;
  o.out_dir = freshDir(std::string("golden_") + GetParam());
  o.render = false;
  o.progress = false;
  const sim::ReplayReport rep = sim::runReplay(world, t, engine, o);
  ASSERT_TRUE(rep.complete);
  ASSERT_EQ(rep.verdicts.size(), t.q.size());
  const std::vector<json> lines = readJsonl(o.out_dir / "contacts.jsonl");
  ASSERT_EQ(lines.size(), t.q.size());

  double rho = 0.0;
  for (const Obstacle& ob : w.scene.obstacles) rho = std::max(rho, ob.samples.covering_radius);
  long first_lp = -1, first_points = -1;
  int misses = 0, sat_contacts = 0;
  for (std::size_t s = 0; s < t.q.size(); ++s) {
    const Result exact = checker.check(t.q[s]);  // the default: exact, verdict only
    Request points_req, lp_req;
    points_req.method = Method::kPoints;
    lp_req.method = Method::kLp;
    lp_req.contacts = ContactMode::kPerPair;
    const Result points = checker.check(t.q[s], points_req);
    const Result lp = checker.check(t.q[s], lp_req);
    EXPECT_EQ(rep.verdicts[s], exact.colliding) << "step " << s;
    EXPECT_EQ(lines[s]["colliding"].get<bool>(), exact.colliding) << "step " << s;
    EXPECT_EQ(exact.colliding, lp.colliding) << "step " << s;
    EXPECT_TRUE(!points.colliding || lp.colliding) << "step " << s;
    if (lp.colliding && !points.colliding) {
      ++misses;
      for (const Contact& c : lp.contacts) EXPECT_GT(c.depth, -rho) << "step " << s;
    }
    if (lp.colliding && first_lp < 0) first_lp = static_cast<long>(s);
    if (points.colliding && first_points < 0) first_points = static_cast<long>(s);

    // Every obstacle contact of the replay has p + n * depth on its link box's surface; a
    // sample's contact lies inside the box, an exact-test contact on the obstacle.
    const sim::StepOutcome so = engine.step(t.q[s], t.time.empty() ? 0.0 : t.time[s]);
    const std::vector<Iso3> X_WL = forwardKinematics(w.robot, t.q[s]);
    for (std::size_t l = 0; l < X_WL.size(); ++l)
      EXPECT_TRUE(so.X_WL[l].matrix() == X_WL[l].matrix()) << "step " << s;
    for (const Contact& c : so.result.contacts) {
      if (c.obstacle < 0) continue;
      const Obb box_W = w.robot.links()[c.link].obb_L->transformed(X_WL[c.link]);
      EXPECT_LE(c.depth, 0.0);
      if (c.point >= 0) {
        EXPECT_TRUE(box_W.contains(c.p_W, 1e-9)) << "step " << s;
      } else {
        // The separating-axis contact: along n the link's projection starts depth before the
        // obstacle's ends (moving the link by -depth * n separates them on that axis).
        ++sat_contacts;
        double lo_link = 1e300, hi_obstacle = -1e300;
        for (const Vec3& v : box_W.corners()) lo_link = std::min(lo_link, c.normal_W.dot(v));
        for (const Vec3& v : w.scene.obstacles[c.obstacle].polyhedron_W.vertices)
          hi_obstacle = std::max(hi_obstacle, c.normal_W.dot(v));
        EXPECT_NEAR(lo_link - hi_obstacle, c.depth, 1e-9) << "step " << s;
      }
      const Polyhedron P = Polyhedron::fromObb(box_W);
      EXPECT_NEAR(P.maxSlack(c.p_W + c.normal_W * c.depth), 0.0, 1e-9) << "step " << s;
    }
  }
  EXPECT_EQ(rep.first_contact_step, first_lp);
  EXPECT_LE(misses, 3);
  ASSERT_GE(first_points, first_lp);
  std::cout << GetParam() << ": first contact at step " << first_lp << " (points: step "
            << first_points << "), " << misses << " step(s) missed by the points method, "
            << sat_contacts << " contact(s) from the exact test\n";
  EXPECT_LE(first_points - first_lp, misses);
}

// The Bullet engine (our algorithms inside btCollisionWorld's pipeline) gives, step by step, the
// checker engine's verdicts, colliding pairs and obstacle contacts (same samples, same depths).
TEST_P(ReplayOnScene, BulletEngineEqualsCheckerEngine) {
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  const sim::Trajectory t = sim::loadTrajectoryCsv(*w.scene.trajectory, w.robot, false);
  const Checker checker(w.robot, w.scene);
  sim::CheckerStepEngine reference(checker);
  sim::BulletStepEngine bullet(w.robot, w.scene, sim::Backend::kCpu);
  EXPECT_EQ(bullet.describe().rfind("bullet", 0), 0u) << bullet.describe();
  auto key = [](const PairHit& p) { return std::tuple(p.link, p.obstacle, p.other_link); };
  int colliding = 0;
  for (std::size_t s = 0; s < t.q.size(); ++s) {
    const sim::StepOutcome a = reference.step(t.q[s], 0.0);
    const sim::StepOutcome b = bullet.step(t.q[s], 0.0);
    ASSERT_EQ(a.result.colliding, b.result.colliding) << "step " << s;
    colliding += b.result.colliding ? 1 : 0;
    std::set<std::tuple<int, int, int>> pa, pb;
    for (const PairHit& p : a.result.pairs) pa.insert(key(p));
    for (const PairHit& p : b.result.pairs) pb.insert(key(p));
    EXPECT_EQ(pa, pb) << "step " << s;
    std::map<std::tuple<int, int, std::int64_t>, double> ca, cb;
    for (const Contact& c : a.result.contacts)
      if (c.obstacle >= 0) ca[{c.link, c.obstacle, c.point}] = c.depth;
    for (const Contact& c : b.result.contacts)
      if (c.obstacle >= 0) cb[{c.link, c.obstacle, c.point}] = c.depth;
    ASSERT_EQ(ca.size(), cb.size()) << "step " << s;
    for (const auto& [k, depth] : ca) {
      ASSERT_TRUE(cb.count(k)) << "step " << s;
      EXPECT_NEAR(cb[k], depth, 1e-12) << "step " << s;
    }
    for (std::size_t l = 0; l < a.X_WL.size(); ++l)
      EXPECT_TRUE(a.X_WL[l].matrix() == b.X_WL[l].matrix()) << "step " << s;
  }
  EXPECT_GT(colliding, 0);
}

INSTANTIATE_TEST_SUITE_P(Scenes, ReplayOnScene, ::testing::Values("scene1", "scene2", "scene3"));

TEST(Replay, ResamplesLinearlyBetweenWaypoints) {
  sim::Trajectory w;
  w.q = {{0.0, 1.0}, {1.0, 1.0}, {1.0, -1.0}};
  w.line = {2, 3, 4};
  const sim::Trajectory same = sim::resampleTrajectory(w, 0.0, 0.5);
  EXPECT_EQ(same.q, w.q);
  EXPECT_EQ(same.time, (std::vector<double>{0.0, 0.5, 1.0}));
  const sim::Trajectory r = sim::resampleTrajectory(w, 4.0, 0.5);  // waypoints 0.5 s apart
  ASSERT_EQ(r.q.size(), 5u);
  EXPECT_EQ(r.q.front(), w.q.front());
  EXPECT_EQ(r.q.back(), w.q.back());
  EXPECT_DOUBLE_EQ(r.q[1][0], 0.5);
  EXPECT_DOUBLE_EQ(r.q[3][1], 0.0);
  EXPECT_DOUBLE_EQ(r.time[3], 0.75);
  // With a time column the CSV's times are used.
  w.time = {0.0, 1.0, 3.0};
  const sim::Trajectory u = sim::resampleTrajectory(w, 1.0, 0.5);
  ASSERT_EQ(u.q.size(), 4u);
  EXPECT_DOUBLE_EQ(u.q[2][1], 0.0);
}

int runCli(const std::string& args) {
  const std::string cmd = std::string(MANIPCD_CLI) + " " + args + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(RunCommand, WritesEveryOutputAndTheyAgree) {
  std::string why;
  if (!render::offscreenRenderingAvailable(&why)) GTEST_SKIP() << why;
  const fs::path out = freshDir("outputs");
  ASSERT_EQ(
      runCli("run --scene scene1 --out " + out.string() + " --every 25 --size 320x240 --video"), 0);
  const std::vector<json> lines = readJsonl(out / "contacts.jsonl");
  ASSERT_EQ(lines.size(), 100u);
  long first = -1;
  std::size_t colliding = 0;
  for (std::size_t s = 0; s < lines.size(); ++s) {
    const json& l = lines[s];
    EXPECT_EQ(l["step"].get<std::size_t>(), s);
    EXPECT_TRUE(l["time"].is_number());
    EXPECT_EQ(l["q"].size(), 6u);
    const bool c = l["colliding"].get<bool>();
    EXPECT_EQ(c, !l["contacts"].empty()) << "step " << s;
    for (const json& k : l["contacts"]) {
      EXPECT_TRUE(k["link"].is_string());
      EXPECT_TRUE(k.contains("obstacle") || k.contains("other_link"));
      EXPECT_EQ(k["point"].size(), 3u);
      EXPECT_EQ(k["normal"].size(), 3u);
      EXPECT_LE(k["depth"].get<double>(), 0.0);
    }
    if (c) {
      ++colliding;
      if (first < 0) first = static_cast<long>(s);
    }
  }
  const json summary = readJson(out / "summary.json");
  EXPECT_TRUE(summary["complete"].get<bool>());
  EXPECT_EQ(summary["steps"].get<std::size_t>(), 100u);
  EXPECT_EQ(summary["colliding_steps"].get<std::size_t>(), colliding);
  EXPECT_EQ(summary["first_contact_step"].get<long>(), first);
  EXPECT_EQ(summary["timing"]["check_us_per_step"].size(), 100u);
  EXPECT_GT(colliding, 0u);
  ASSERT_EQ(summary["frames"].size(), 4u);
  for (const char* f : {"frames/frame_0000.png", "frames/frame_0025.png", "frames/frame_0050.png",
                        "frames/frame_0075.png"}) {
    const render::Image img = render::readPng(out / f);
    EXPECT_EQ(img.width, 320);
    EXPECT_EQ(img.height, 240);
  }
  const render::Image sheet = render::readPng(out / "contact_sheet.png");
  EXPECT_GT(sheet.width, 320);
  // Video: written when ffmpeg is there, otherwise the summary says why not.
  if (summary["video"].is_null()) {
    bool said = false;
    for (const json& n : summary["notes"])
      said |= n.get<std::string>().find("ffmpeg") != std::string::npos;
    EXPECT_TRUE(said) << summary["notes"].dump();
  } else {
    EXPECT_GT(fs::file_size(out / "replay.mp4"), 0u);
  }
  expectNoTemporaries(out);

  // --no-render: the same verdicts, no frames.
  const fs::path bare = freshDir("bare");
  ASSERT_EQ(runCli("run --scene scene1 --out " + bare.string() + " --no-render"), 0);
  const std::vector<json> bare_lines = readJsonl(bare / "contacts.jsonl");
  ASSERT_EQ(bare_lines.size(), lines.size());
  for (std::size_t s = 0; s < lines.size(); ++s)
    EXPECT_EQ(bare_lines[s]["colliding"], lines[s]["colliding"]);
  EXPECT_TRUE(fs::is_empty(bare / "frames"));
  EXPECT_FALSE(fs::exists(bare / "contact_sheet.png"));
}

TEST(RunCommand, BadArgumentsAreOneLineErrors) {
  EXPECT_EQ(runCli("run --size 10 --no-render --out " + freshDir("bad").string()), 2);
  EXPECT_EQ(runCli("run --every 0 --out " + freshDir("bad").string()), 2);
  EXPECT_EQ(runCli("run --backend tpu --out " + freshDir("bad").string()), 2);
  EXPECT_EQ(runCli("run --scene nope --out " + freshDir("bad").string()), 2);
  const fs::path bad_cam = freshDir("badcam");
  std::ofstream(bad_cam / "cam.yaml") << "eye: [1, 2]\ntarget: [0, 0, 0]\n";
  EXPECT_EQ(runCli("run --camera " + (bad_cam / "cam.yaml").string() + " --out " +
                   (bad_cam / "out").string()),
            2);
  EXPECT_FALSE(fs::exists(bad_cam / "out" / "summary.json"));
}

using test::slurp;

// --engine picks the engine (bullet by default) and says so in summary.json; --backend gpu
// without a GPU warns on one line and runs on the CPU; bad choices are exit code 2.
TEST(RunCommand, EngineAndBackendOptions) {
  const fs::path dir = freshDir("engines");
  ASSERT_EQ(runCli("run --no-render --quiet --out " + (dir / "bullet").string()), 0);
  ASSERT_EQ(runCli("run --no-render --quiet --engine checker --out " + (dir / "checker").string()),
            0);
  const json sb = readJson(dir / "bullet" / "summary.json");
  const json sc = readJson(dir / "checker" / "summary.json");
  EXPECT_EQ(sb["engine"].get<std::string>().rfind("bullet", 0), 0u) << sb["engine"];
  EXPECT_EQ(sc["engine"].get<std::string>().rfind("checker", 0), 0u) << sc["engine"];
  EXPECT_EQ(sb["verdicts"], sc["verdicts"]);
  EXPECT_EQ(sb["first_contact_step"], sc["first_contact_step"]);

  const std::string cmd = std::string(MANIPCD_CLI) + " run --no-render --quiet --backend gpu --out " +
                          (dir / "gpu").string() + " >/dev/null 2>" + (dir / "gpu.err").string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const std::string err = slurp(dir / "gpu.err");
  const json sg = readJson(dir / "gpu" / "summary.json");
  EXPECT_EQ(sg["verdicts"], sb["verdicts"]);
  if (sg["engine"].get<std::string>().find("gpu") == std::string::npos) {
    // No GPU here: exactly one warning line.
    EXPECT_NE(err.find("warning: --backend gpu"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }

  EXPECT_EQ(runCli("run --engine lp --out " + (dir / "bad").string()), 2);
  EXPECT_EQ(runCli("run --dynamics --engine checker --out " + (dir / "bad").string()), 2);
  EXPECT_FALSE(fs::exists(dir / "bad" / "summary.json"));
}

// --dynamics writes the same files; q is the measured one (close to, not equal to, the command).
TEST(RunCommand, DynamicsWritesTheSameOutputs) {
  const fs::path dir = freshDir("dynamics");
  ASSERT_EQ(runCli("run --dynamics --no-render --quiet --out " + dir.string()), 0);
  const json summary = readJson(dir / "summary.json");
  EXPECT_TRUE(summary["complete"].get<bool>());
  EXPECT_NE(summary["engine"].get<std::string>().find("dynamics"), std::string::npos);
  const std::vector<json> lines = readJsonl(dir / "contacts.jsonl");
  ASSERT_EQ(lines.size(), 100u);
  for (const json& l : lines) {
    ASSERT_EQ(l["q"].size(), 6u);
    EXPECT_EQ(l["colliding"].get<bool>(), !l["contacts"].empty());
    for (const json& c : l["contacts"]) {
      EXPECT_LE(c["depth"].get<double>(), 0.0);
      EXPECT_TRUE(c.contains("obstacle"));  // no self-collision in the physics replay
    }
  }
  // Step 0 starts at the commanded pose exactly.
  const sim::Trajectory t = sim::loadTrajectoryCsv(
      *test::loadBuiltinScenario("scene1").scene.trajectory, test::loadBuiltinScenario("scene1").robot,
      false);
  for (std::size_t j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(lines[0]["q"][j].get<double>(), t.q[0][j]);
}

// A bad mass in a scene is a one-line error naming the file, exit code 2, no output.
TEST(RunCommand, BadMassIsRejected) {
  const fs::path dir = freshDir("badmass");
  std::ofstream(dir / "s.yaml") << "robot: " << MANIPCD_TEST_ASSETS_DIR
                                << "/robots/rv2fq/rv2fq.urdf\nobstacles:\n  - name: b\n    box: "
                                   "{size: [0.1, 0.1, 0.1]}\n    mass: -2\n";
  const std::string cmd = std::string(MANIPCD_CLI) + " run --dynamics --no-render --scene " +
                          (dir / "s.yaml").string() + " --out " + (dir / "out").string() +
                          " >/dev/null 2>" + (dir / "err").string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string err = slurp(dir / "err");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("s.yaml"), std::string::npos) << err;
  EXPECT_NE(err.find("mass"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}

TEST(RunCommand, CameraFileIsUsed) {
  std::string why;
  if (!render::offscreenRenderingAvailable(&why)) GTEST_SKIP() << why;
  const fs::path dir = freshDir("camera");
  std::ofstream(dir / "cam.yaml") << "eye: [0.5, 2.5, 1.0]\ntarget: [0.2, 0, 0.4]\nfov: 35\n";
  ASSERT_EQ(runCli("run --camera " + (dir / "cam.yaml").string() +
                   " --every 50 --size 160x120 --out " + (dir / "out").string()),
            0);
  const json cam = readJson(dir / "out" / "summary.json")["camera"];
  EXPECT_EQ(cam["eye"], json::array({0.5, 2.5, 1.0}));
  EXPECT_EQ(cam["fov"].get<double>(), 35.0);
  EXPECT_EQ(render::readPng(dir / "out" / "frames" / "frame_0050.png").width, 160);
}

TEST(RunCommand, InterruptLeavesCompleteFilesAndAnIncompleteSummary) {
  std::string why;
  if (!render::offscreenRenderingAvailable(&why)) GTEST_SKIP() << why;
  const fs::path out = freshDir("interrupted");
  // 200 Hz over the 10 s default trajectory: about 2000 frames, far more than we wait for.
  const std::string out_s = out.string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(MANIPCD_CLI, MANIPCD_CLI, "run", "--scene", "scene1", "--rate", "200", "--size",
            "320x240", "--out", out_s.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  auto frames = [&] {
    std::size_t n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out / "frames", ec))
      n += e.path().extension() == ".png";
    return n;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (frames() < 5 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(frames(), 5u) << "no frames appeared";
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);

  const json summary = readJson(out / "summary.json");
  EXPECT_FALSE(summary["complete"].get<bool>());
  EXPECT_EQ(summary["status"], "interrupted");
  const std::size_t listed = summary["frames"].size();
  EXPECT_GE(listed, 5u);
  EXPECT_LT(listed, summary["steps"].get<std::size_t>());
  std::set<std::string> on_disk;
  for (const auto& e : fs::directory_iterator(out / "frames")) {
    on_disk.insert("frames/" + e.path().filename().string());
    const render::Image img = render::readPng(e.path());  // throws on a truncated PNG
    EXPECT_EQ(img.width, 320);
  }
  EXPECT_EQ(on_disk.size(), listed);
  for (const json& f : summary["frames"]) EXPECT_TRUE(on_disk.count(f.get<std::string>())) << f;
  const std::vector<json> lines = readJsonl(out / "contacts.jsonl");
  EXPECT_EQ(lines.size(), summary["steps_done"].get<std::size_t>());
  expectNoTemporaries(out);
}

}  // namespace
}  // namespace manipcd
