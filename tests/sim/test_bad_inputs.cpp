// The catalogue of bad inputs (issue 7): one row per malformed input class, run through the built
// tool as a user would. Every row must end with the expected exit code and exactly one line on
// stderr containing the expected text, no crash, and no output file or temporary left behind.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "util/cli.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;

struct Row {
  const char* name;     ///< the input class
  std::map<std::string, std::string> files;  ///< written into the row's directory first
  std::string args;     ///< {dir} is the row's directory, {data} tests/data, {assets} assets/
  int exit_code;
  std::string message;  ///< must appear in the one stderr line ({dir} substituted)
  std::vector<std::string> must_not_exist = {"out.json"};
};

std::string substitute(std::string s, const fs::path& dir) {
  const std::pair<std::string, std::string> keys[] = {
      {"{dir}", dir.string()}, {"{data}", MANIPCD_TEST_DATA_DIR}, {"{assets}", MANIPCD_TEST_ASSETS_DIR}};
  for (const auto& [key, value] : keys) {
    for (std::size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size()))
      s.replace(at, key.size(), value);
  }
  return s;
}

using test::CliRun;
using test::slurp;

CliRun runCli(const std::string& args, const fs::path& log_dir) {
  return test::runCli(MANIPCD_CLI, args, log_dir);
}

// Scene YAML around one URDF (and SRDF) with a single box obstacle.
std::string sceneFor(const std::string& urdf, const std::string& srdf = "") {
  std::string s = "robot: " + urdf + "\n";
  if (!srdf.empty()) s += "srdf: " + srdf + "\n";
  return s + "obstacles:\n  - name: b\n    pose: {xyz: [0.5, 0, 0]}\n    box: {size: [0.1, 0.1, 0.1]}\n";
}

// Scene YAML with one mesh obstacle.
std::string meshScene(const std::string& file, bool convex) {
  return std::string("obstacles:\n  - name: m\n    mesh: {file: ") + file +
         ", convex: " + (convex ? "true" : "false") + "}\n";
}

// Scene YAML with one point-cloud obstacle (and the built-in robot, so commands get past it).
std::string cloudScene(const std::string& file, const std::string& extra = "") {
  return "robot: {assets}/robots/rv2fq/rv2fq.urdf\nobstacles:\n  - name: scan\n    pointcloud: {file: " +
         file + extra + "}\n";
}

// A binary little-endian PLY header for `n` float vertices.
std::string plyHeader(long long n) {
  return "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) +
         "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
}

// A one-link URDF whose collision geometry is `geometry`.
std::string oneLinkUrdf(const std::string& geometry) {
  return "<robot name=\"r\"><link name=\"a\"><collision><geometry>" + geometry +
         "</geometry></collision></link><link name=\"b\"><collision><geometry><box size=\"0.1 "
         "0.1 0.1\"/></geometry></collision></link><joint name=\"j\" type=\"revolute\"><parent "
         "link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" "
         "effort=\"1\" velocity=\"1\"/></joint></robot>\n";
}

const char* kUrdfHead =
    "<robot name=\"r\"><link name=\"a\"><collision><geometry><box size=\"0.1 0.1 0.1\"/>"
    "</geometry></collision></link><link name=\"b\"><collision><geometry><box size=\"0.1 0.1 "
    "0.1\"/></geometry></collision></link>";

// An L-shaped prism (non-convex), 12 triangles... as OBJ: the notch vertex lies inside the hull.
const char* kLShapeObj =
    "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\n"
    "v 0 0 1\nv 2 0 1\nv 2 1 1\nv 1 1 1\nv 1 2 1\nv 0 2 1\n"
    "f 1 3 2\nf 1 4 3\nf 1 6 4\nf 4 6 5\n"
    "f 7 8 9\nf 7 9 10\nf 7 10 12\nf 10 11 12\n"
    "f 1 2 8\nf 1 8 7\nf 2 3 9\nf 2 9 8\nf 3 4 10\nf 3 10 9\n"
    "f 4 5 11\nf 4 11 10\nf 5 6 12\nf 5 12 11\nf 6 1 7\nf 6 7 12\n";

const char* kFlatObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n";

// <root><a><a>...</a></a></root>, `levels` deep in all, on one line.
std::string nested(const std::string& root, int levels) {
  std::string s = "<" + root + " name=\"r\">";
  for (int i = 1; i < levels; ++i) s += "<a>";
  for (int i = 1; i < levels; ++i) s += "</a>";
  return s + "</" + root + ">\n";
}

// A URDF whose `links` links form one chain of fixed joints, on one line.
std::string chain(int links) {
  std::string s = "<robot name=\"r\"><link name=\"l0\"/>";
  for (int i = 1; i < links; ++i) {
    const std::string l = std::to_string(i), p = std::to_string(i - 1);
    s += "<link name=\"l" + l + "\"/><joint name=\"j" + l + "\" type=\"fixed\"><parent link=\"l" +
         p + "\"/><child link=\"l" + l + "\"/></joint>";
  }
  return s + "</robot>\n";
}

const char* kCsvHeader = "j1,j2,j3,j4,j5,j6\n";

// A Collada file around one <triangles> element whose index list follows (kColladaHead + "<p>...
// </p>" + kColladaTail); the <p> element is on line 7.
const char* kColladaHead =
    "<?xml version=\"1.0\"?>\n"
    "<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
    "<library_geometries><geometry id=\"g\"><mesh>\n"
    "<source id=\"p\"><float_array id=\"pa\" count=\"12\">0 0 0 1 0 0 0 1 0 0 0 1</float_array>\n"
    "<technique_common><accessor source=\"#pa\" count=\"4\" stride=\"3\"><param name=\"X\" "
    "type=\"float\"/><param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/>"
    "</accessor></technique_common></source>\n"
    "<vertices id=\"v\"><input semantic=\"POSITION\" source=\"#p\"/></vertices>\n"
    "<triangles count=\"4\"><input semantic=\"VERTEX\" source=\"#v\" offset=\"0\"/>";
const char* kColladaTail =
    "</triangles>\n</mesh></geometry></library_geometries>\n"
    "<library_visual_scenes><visual_scene id=\"s\"><node><instance_geometry url=\"#g\"/></node>"
    "</visual_scene></library_visual_scenes>\n"
    "<scene><instance_visual_scene url=\"#s\"/></scene>\n</COLLADA>\n";

// The Collada file of issue 16, as reported: valid but for `jount` in place of `count`.
const char* kCrashingColladaText = R"(<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" jount="12">0 0 0 1 0 0 0 1 0 0 0 1</float_array>
<technique_common><accessor source="#pa" count="4" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="4"><input semantic="VERTEX" source="#v" offset="0"/><p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
const std::map<std::string, std::string> kCrashingCollada = {
    {"s.yaml", "obstacles: [{name: part, mesh: {file: part.dae}}]\n"},
    {"part.dae", kCrashingColladaText}};
const char* kCrashMessage =
    "{dir}/part.dae: cannot read mesh: the mesh reader crashed on this file (signal 11";

std::vector<Row> makeRows() {
  const std::string check = "check --quiet --json {dir}/out.json ";
  const std::string traj = check + "--scene scene1 --trajectory {dir}/t.csv";
  const std::string self_pairs = "self_collision_pairs: [[link1, nosuchlink]]\n";
  std::string stl_header(80, ' ');
  return {
      // ---- URDF (urdfdom, TinyXML, link geometry) ----
      {"urdf truncated", {{"s.yaml", sceneFor("r.urdf")}, {"r.urdf", std::string(kUrdfHead).substr(0, 120)}},
       "info --scene {dir}/s.yaml", 2, "malformed XML"},
      {"urdf missing file", {{"s.yaml", sceneFor("nosuch.urdf")}}, "info --scene {dir}/s.yaml", 2,
       "URDF file not found"},
      {"urdf wrong type (text as a number)",
       {{"s.yaml", sceneFor("r.urdf")}, {"r.urdf", oneLinkUrdf("<box size=\"big 0.1 0.1\"/>")}},
       "info --scene {dir}/s.yaml", 2, "invalid URDF"},
      {"urdf NaN size",
       {{"s.yaml", sceneFor("r.urdf")}, {"r.urdf", oneLinkUrdf("<box size=\"nan 0.1 0.1\"/>")}},
       "info --scene {dir}/s.yaml", 2, "invalid URDF: Unable to parse component [nan]"},
      {"urdf inf size",
       {{"s.yaml", sceneFor("r.urdf")}, {"r.urdf", oneLinkUrdf("<box size=\"inf 0.1 0.1\"/>")}},
       "info --scene {dir}/s.yaml", 2, "invalid URDF: Unable to parse component [inf]"},
      {"urdf huge size",
       {{"s.yaml", sceneFor("r.urdf")}, {"r.urdf", oneLinkUrdf("<box size=\"1e300 1e300 1e300\"/>")}},
       "info --scene {dir}/s.yaml", 2, "too large"},
      {"urdf zero-volume OBB",
       {{"s.yaml", sceneFor("r.urdf")}, {"r.urdf", oneLinkUrdf("<box size=\"0.1 0.1 0\"/>")}},
       "info --scene {dir}/s.yaml", 2, "zero or negative size"},
      {"urdf degenerate (flat) mesh",
       {{"s.yaml", sceneFor("r.urdf")},
        {"r.urdf", oneLinkUrdf("<mesh filename=\"flat.obj\"/>")},
        {"flat.obj", kFlatObj}},
       "info --scene {dir}/s.yaml", 2, "link 'a'"},
      {"urdf missing mesh",
       {{"s.yaml", sceneFor("r.urdf")}, {"r.urdf", oneLinkUrdf("<mesh filename=\"gone.stl\"/>")}},
       "info --scene {dir}/s.yaml", 2, "not found"},
      {"urdf unknown child link",
       {{"s.yaml", sceneFor("r.urdf")},
        {"r.urdf", std::string(kUrdfHead) +
                       "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child "
                       "link=\"ghost\"/></joint></robot>"}},
       "info --scene {dir}/s.yaml", 2, "invalid URDF"},
      {"urdf unsupported joint type",
       {{"s.yaml", sceneFor("{data}/robots/floating_joint.urdf")}}, "info --scene {dir}/s.yaml",
       2, "not supported"},
      {"urdf zero joint axis",
       {{"s.yaml", sceneFor("r.urdf")},
        {"r.urdf", std::string(kUrdfHead) +
                       "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child "
                       "link=\"b\"/><axis xyz=\"0 0 0\"/><limit lower=\"-1\" upper=\"1\" "
                       "effort=\"1\" velocity=\"1\"/></joint></robot>"}},
       "info --scene {dir}/s.yaml", 2, "zero axis"},
      {"urdf inverted limits",
       {{"s.yaml", sceneFor("r.urdf")},
        {"r.urdf", std::string(kUrdfHead) +
                       "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child "
                       "link=\"b\"/><axis xyz=\"0 0 1\"/><limit lower=\"1\" upper=\"-1\" "
                       "effort=\"1\" velocity=\"1\"/></joint></robot>"}},
       "info --scene {dir}/s.yaml", 2, "not an interval"},
      // Regression (fuzz_urdf): urdfdom accepted a joint whose parent is its child; the links
      // past it vanished from the robot (and leaked).
      {"urdf joint whose parent is its child",
       {{"s.yaml", sceneFor("r.urdf")},
        {"r.urdf", std::string(kUrdfHead) +
                       "<joint name=\"j\" type=\"revolute\"><parent link=\"b\"/><child "
                       "link=\"b\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" "
                       "effort=\"1\" velocity=\"1\"/></joint></robot>"}},
       "info --scene {dir}/s.yaml", 2, "joint 'j': link 'b' is both its parent and its child"},
      // ... and crashed (stack overflow) on a link that is the child of two joints.
      {"urdf link with two parent joints (a cycle)",
       {{"s.yaml", sceneFor("r.urdf")},
        {"r.urdf", std::string(kUrdfHead) +
                       "<link name=\"c\"/><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/>"
                       "<child link=\"b\"/></joint><joint name=\"k\" type=\"fixed\"><parent "
                       "link=\"b\"/><child link=\"c\"/></joint><joint name=\"l\" type=\"fixed\">"
                       "<parent link=\"c\"/><child link=\"b\"/></joint></robot>"}},
       "info --scene {dir}/s.yaml", 2, "joint 'l': link 'b' is already the child of another joint"},
      {"urdf joint cycle without a root",
       {{"s.yaml", sceneFor("r.urdf")},
        {"r.urdf", std::string(kUrdfHead) +
                       "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child "
                       "link=\"b\"/></joint><joint name=\"k\" type=\"fixed\"><parent "
                       "link=\"b\"/><child link=\"a\"/></joint></robot>"}},
       "info --scene {dir}/s.yaml", 2, "joints form a cycle through link 'a'"},
      // Issue 16 (found while hardening the loaders): TinyXML parses and frees nested elements
      // recursively; 200,000 levels overflowed the stack (SIGSEGV).
      {"urdf nested 200,000 levels deep",
       {{"s.yaml", sceneFor("r.urdf")}, {"r.urdf", nested("robot", 200000)}},
       "info --scene {dir}/s.yaml", 2, "{dir}/r.urdf:1: malformed XML: elements nested deeper than 256 levels"},
      // ... and a 100,000-link chain (10 MB) did not load in minutes (quadratic in the chain).
      {"urdf chain of 100,000 links",
       {{"s.yaml", sceneFor("r.urdf")}, {"r.urdf", chain(100000)}},
       "info --scene {dir}/s.yaml", 2, "{dir}/r.urdf:1: more than 1000 links; manipcd supports at most 1000"},
      {"urdf empty file", {{"s.yaml", sceneFor("r.urdf")}, {"r.urdf", ""}},
       "info --scene {dir}/s.yaml", 2, "r.urdf"},
      // ---- SRDF ----
      {"srdf truncated",
       {{"s.yaml", sceneFor("{data}/robots/three_joint_arm.urdf", "r.srdf")},
        {"r.srdf", "<robot name=\"three_joint_arm\"><disable_collisions link1=\"base\""}},
       "info --scene {dir}/s.yaml", 2, "malformed XML"},
      {"srdf unknown link",
       {{"s.yaml", sceneFor("{data}/robots/three_joint_arm.urdf", "{data}/robots/unknown_link.srdf")}},
       "info --scene {dir}/s.yaml", 2, "unknown link"},
      {"srdf wrong root element",
       {{"s.yaml", sceneFor("{data}/robots/three_joint_arm.urdf", "r.srdf")},
        {"r.srdf", "<robt name=\"x\"/>"}},
       "info --scene {dir}/s.yaml", 2, "root element must be <robot>"},
      {"srdf missing attribute",
       {{"s.yaml", sceneFor("{data}/robots/three_joint_arm.urdf", "r.srdf")},
        {"r.srdf", "<robot name=\"x\"><disable_collisions link1=\"base\"/></robot>"}},
       "info --scene {dir}/s.yaml", 2, "needs link1 and link2"},
      {"srdf nested 200,000 levels deep",
       {{"s.yaml", sceneFor("{data}/robots/three_joint_arm.urdf", "r.srdf")},
        {"r.srdf", nested("robot", 200000)}},
       "info --scene {dir}/s.yaml", 2, "{dir}/r.srdf:1: malformed XML: elements nested deeper than 256 levels"},
      // Regression (fuzz_srdf, issue 16 campaign): a UTF-8 lead byte as the last byte of the
      // file made TinyXML read past its buffer (ASan); text that is not UTF-8 is refused first.
      {"srdf truncated UTF-8 sequence at the end",
       {{"s.yaml", sceneFor("{data}/robots/three_joint_arm.urdf", "r.srdf")},
        {"r.srdf", "<robot name=\"r\"><a>&&&\xc5\xc5&>\xe2"}},
       "info --scene {dir}/s.yaml", 2, "{dir}/r.srdf:1: malformed XML: not valid UTF-8"},
      {"srdf missing file",
       {{"s.yaml", sceneFor("{data}/robots/three_joint_arm.urdf", "gone.srdf")}},
       "info --scene {dir}/s.yaml", 2, "SRDF file not found"},
      // ---- scene YAML ----
      {"yaml truncated", {{"s.yaml", "obstacles:\n  - name: a\n    box: {size: [1, 2"}},
       "info --scene {dir}/s.yaml", 2, "YAML syntax error"},
      {"yaml empty file", {{"s.yaml", ""}}, "info --scene {dir}/s.yaml", 2, "scene file is empty"},
      {"yaml wrong type",
       {{"s.yaml", "obstacles:\n  - name: a\n    box: {size: [big, 1, 1]}\n"}},
       "info --scene {dir}/s.yaml", 2, "must be a number"},
      {"yaml not a mapping", {{"s.yaml", "- just\n- a list\n"}}, "info --scene {dir}/s.yaml", 2,
       "must be a mapping"},
      {"yaml NaN", {{"s.yaml", "obstacles:\n  - name: a\n    box: {size: [.nan, 1, 1]}\n"}},
       "info --scene {dir}/s.yaml", 2, "must be finite"},
      {"yaml inf", {{"s.yaml", "obstacles:\n  - name: a\n    pose: {xyz: [.inf, 0, 0]}\n    box: {size: [1, 1, 1]}\n"}},
       "info --scene {dir}/s.yaml", 2, "must be finite"},
      {"yaml huge box",
       {{"s.yaml", "obstacles:\n  - name: a\n    box: {size: [1e300, 1e300, 1e300]}\n"}},
       "info --scene {dir}/s.yaml", 2, "too large"},
      {"yaml huge integer", {{"s.yaml", "sampling: {subdivisions: 99999999999999999999}\nobstacles:\n  - name: a\n    box: {size: [1, 1, 1]}\n"}},
       "info --scene {dir}/s.yaml", 2, "subdivisions must be an integer"},
      {"yaml zero-volume box", {{"s.yaml", "obstacles:\n  - name: a\n    box: {size: [1, 1, 0]}\n"}},
       "info --scene {dir}/s.yaml", 2, "box size must be positive"},
      {"yaml degenerate convex (flat)",
       {{"s.yaml", "obstacles:\n  - name: a\n    convex: {vertices: [[0,0,0],[1,0,0],[0,1,0],[1,1,0]]}\n"}},
       "info --scene {dir}/s.yaml", 2, "flat"},
      {"yaml empty obstacle list", {{"s.yaml", "obstacles: []\n"}}, "info --scene {dir}/s.yaml",
       2, "obstacles list is empty"},
      {"yaml unknown link", {{"s.yaml", self_pairs + sceneFor("{assets}/robots/rv2fq/rv2fq.urdf")}},
       "info --scene {dir}/s.yaml", 2, "unknown link 'nosuchlink'"},
      {"yaml unknown key", {{"s.yaml", "obstacles:\n  - name: a\n    box: {size: [1, 1, 1], colour: red}\n"}},
       "info --scene {dir}/s.yaml", 2, "unknown key 'colour'"},
      // The point-count rows fail on the count, before any point is built: their message is the
      // loader's precheck (ctest's timeout, not a timed assertion, catches a loader that hangs).
      {"yaml 10M-point scene (subdivisions)",
       {{"s.yaml", "obstacles:\n  - name: a\n    box: {size: [1, 1, 1]}\n    sampling: {subdivisions: 1300}\n"}},
       "info --scene {dir}/s.yaml", 2, "above the limit of 5000000"},
      {"yaml 10M-point scene (uniform count)",
       {{"s.yaml", "obstacles:\n  - name: a\n    box: {size: [1, 1, 1]}\n    sampling: {count: 10000000}\n"}},
       "info --scene {dir}/s.yaml", 2, "above the limit of 5000000"},
      {"yaml 10M-point scene (tiny spacing)",
       {{"s.yaml", "obstacles:\n  - name: a\n    box: {size: [1, 1, 1]}\n    sampling: {spacing: 1e-300}\n"}},
       "info --scene {dir}/s.yaml", 2, "above the limit of 5000000"},
      {"yaml missing scene file", {}, "info --scene {dir}/nosuch.yaml", 2, "scene file not found"},
      // ---- meshes through assimp ----
      {"mesh missing file", {{"s.yaml", meshScene("gone.stl", false)}},
       "info --scene {dir}/s.yaml", 2, "not found"},
      {"mesh empty file", {{"s.yaml", meshScene("m.stl", false)}, {"m.stl", ""}},
       "info --scene {dir}/s.yaml", 2, "cannot read mesh"},
      {"mesh truncated binary STL",
       {{"s.yaml", meshScene("m.stl", false)},
        {"m.stl", stl_header + std::string("\x0c\x00\x00\x00", 4) + std::string(30, '\0')}},
       "info --scene {dir}/s.yaml", 2, "m.stl"},
      {"mesh garbage", {{"s.yaml", meshScene("m.obj", false)}, {"m.obj", "\x7f\x01garbage\xff\n"}},
       "info --scene {dir}/s.yaml", 2, "m.obj"},
      {"mesh face index out of range",
       {{"s.yaml", meshScene("m.obj", false)}, {"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n"}},
       "info --scene {dir}/s.yaml", 2, "m.obj"},
      {"mesh NaN vertex",
       {{"s.yaml", meshScene("m.obj", false)},
        {"m.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"}},
       "info --scene {dir}/s.yaml", 2, "m.obj"},
      {"mesh huge coordinates",
       {{"s.yaml", meshScene("m.obj", false)},
        {"m.obj", "v 0 0 0\nv 1e300 0 0\nv 0 1e300 0\nv 0 0 1e300\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"}},
       "info --scene {dir}/s.yaml", 2, "non-finite vertex"},
      {"mesh degenerate (flat)", {{"s.yaml", meshScene("m.obj", false)}, {"m.obj", kFlatObj}},
       "info --scene {dir}/s.yaml", 2, "flat"},
      {"mesh non-convex where convex is required",
       {{"s.yaml", meshScene("m.obj", true)}, {"m.obj", kLShapeObj}},
       "info --scene {dir}/s.yaml", 2, "declared convex but is not"},
      // Regression (fuzz_mesh): assimp's PLY reader never returned on this header.
      {"mesh PLY header without end_header",
       {{"s.yaml", meshScene("m.ply", false)},
        {"m.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float "
                  "y\nproperty float z\nend_headeb\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"}},
       "info --scene {dir}/s.yaml", 2, "no end_header"},
      // Regression (fuzz_mesh): ... nor on one whose end_header line has trailing characters.
      {"mesh PLY end_header with a suffix",
       {{"s.yaml", meshScene("m.ply", false)},
        {"m.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nend_headerp\n"
                  "0 0 0\n"}},
       "info --scene {dir}/s.yaml", 2, "no end_header"},
      // Regression (fuzz_mesh): a malformed OFF vertex line made assimp abort in post-processing.
      {"mesh malformed OFF",
       {{"s.yaml", meshScene("m.off", false)},
        {"m.off", "OFF\n4 4 6\n0 0 0\n\xc4" "1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n"
                  "3 1 2 3\n"}},
       "info --scene {dir}/s.yaml", 2, "m.off"},
      // Regression (fuzz_mesh): a PLY whose z property is misspelt, with junk faces after the
      // data, made assimp 5.2's Triangulate/SortByPType steps abort (the loader now fans
      // polygons itself): what is left of it is three distinct points, no solid.
      {"mesh PLY with a broken property (assimp post-processing abort)",
       {{"s.yaml", meshScene("m.ply", false)},
        {"m.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float "
                  "y\nprope`ty float z\nelement face 4\nproperty list uchar int vertex_indices\n"
                  "end_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\nt ascii "
                  "1.0\nelement vertex 4\nproperty float x\nproperty float y\nprope`ty float "
                  "z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 "
                  "0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n3 1 2 3\n"}},
       "info --scene {dir}/s.yaml", 2, "obstacle 'm': a convex solid needs at least 4 vertices"},
      // Regression (fuzz_mesh, issue 16 campaign): assimp reads this broken PLY as a mesh without
      // a single vertex; decoding that empty reply passed a null pointer to memcpy (UBSan).
      {"mesh PLY read as no vertices at all",
       {{"s.yaml", meshScene("m.ply", false)},
        {"m.ply", std::string("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\npropert"
                              "y float y\npoat x\nproperty float y\nproperty float z\nelement fac"
                              "e 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 "
                              "0 0\n0 1 0\n0 0OFF3 0 2roperty float z\nelement face 4\nproperty l"
                              "ist uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0"
                              " 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n", 344)}},
       "info --scene {dir}/s.yaml", 2, "{dir}/m.ply: mesh has no triangles"},
      // Regression (fuzz_mesh): a non-digit in a Collada index list made assimp 5.2 append
      // indices forever (memory exhausted); rejected before assimp reads the file.
      {"mesh Collada index list with a non-integer",
       {{"s.yaml", meshScene("m.dae", false)},
        {"m.dae", std::string(kColladaHead) + "<p>0 2 1 \xda 1 3 0 3 2 1 2 3</p>" + kColladaTail}},
       "info --scene {dir}/s.yaml", 2, "{dir}/m.dae:7: cannot read mesh: Collada <p> index list"},
      // Issue 16: a typo in a float_array attribute (jount for count) crashes assimp 5.2's
      // Collada importer (SIGSEGV). assimp runs in the mesh reader helper, so the crash ends
      // the helper only; every command that loads the scene reports it.
      {"mesh Collada that crashes assimp (info)", kCrashingCollada, "info --scene {dir}/s.yaml", 2,
       kCrashMessage},
      {"mesh Collada that crashes assimp (check)", kCrashingCollada,
       "check --quiet --scene {dir}/s.yaml --json {dir}/out.json", 2, kCrashMessage},
      {"mesh Collada that crashes assimp (run)", kCrashingCollada,
       "run --quiet --no-render --scene {dir}/s.yaml --out {dir}/out", 2, kCrashMessage, {"out"}},
      {"mesh Collada that crashes assimp (validate)", kCrashingCollada,
       "validate --quiet --configs 2 --scene {dir}/s.yaml --out {dir}/out", 2, kCrashMessage,
       {"out"}},
      {"urdf link mesh Collada that crashes assimp",
       {{"s.yaml", sceneFor("r.urdf")},
        {"r.urdf", oneLinkUrdf("<mesh filename=\"part.dae\"/>")},
        {"part.dae", kCrashingColladaText}},
       "info --scene {dir}/s.yaml", 2, kCrashMessage},
      {"mesh zipped Collada (.zae)", {{"s.yaml", meshScene("m.zae", false)}, {"m.zae", "PK"}},
       "info --scene {dir}/s.yaml", 2, "unsupported mesh format: zipped Collada"},
      // ---- point clouds (issue 15), read by the same helper ----
      {"cloud NaN point", {{"s.yaml", cloudScene("c.xyz")}, {"c.xyz", "0.5 0 0.2\n0.5 nan 0.2\n"}},
       "info --scene {dir}/s.yaml", 2, "c.xyz: cannot read point cloud: point 1 is not finite"},
      {"cloud empty", {{"s.yaml", cloudScene("c.ply")}, {"c.ply", plyHeader(0)}},
       "info --scene {dir}/s.yaml", 2, "c.ply' has no points"},
      {"cloud truncated binary PLY",
       {{"s.yaml", cloudScene("c.ply")}, {"c.ply", plyHeader(10) + std::string(12 * 9 + 5, '\0')}},
       "info --scene {dir}/s.yaml", 2, "truncated: the header declares 10 vertices, the data ends at vertex 9"},
      {"cloud truncated binary PCD",
       {{"s.yaml", cloudScene("c.pcd")},
        {"c.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4\nHEIGHT 1\nPOINTS 4\nDATA binary\n" +
                      std::string(12 * 3, '\0')}},
       "info --scene {dir}/s.yaml", 2, "truncated: the header declares 4 points, the data ends at point 3"},
      {"cloud truncated XYZ line", {{"s.yaml", cloudScene("c.xyz")}, {"c.xyz", "0.5 0 0.2\n0.5 0."}},
       "info --scene {dir}/s.yaml", 2, "c.xyz: cannot read point cloud: line 2: expected three numbers"},
      {"cloud millions above the limit (PLY header)",
       {{"s.yaml", cloudScene("c.ply")}, {"c.ply", plyHeader(20'000'000)}}, "info --scene {dir}/s.yaml", 2,
       "declares 20000000 points, above the limit of 5000000"},
      {"cloud millions above the limit (PCD header)",
       {{"s.yaml", cloudScene("c.pcd")},
        {"c.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3000\nHEIGHT 3000\nDATA binary\n"}},
       "info --scene {dir}/s.yaml", 2, "declares 9000000 points, above the limit of 5000000"},
      {"cloud above the limit (XYZ, no header)",
       {{"s.yaml", cloudScene("c.xyz")}, {"c.xyz", [] {
          std::string t;
          t.reserve(6 * 5'000'001);
          for (int i = 0; i < 5'000'001; ++i) t += "1 1 1\n";
          return t;
        }()}},
       "info --scene {dir}/s.yaml", 2, "holds more than 5000000 points, the limit"},
      {"cloud unknown format", {{"s.yaml", cloudScene("c.las")}, {"c.las", "LASF"}},
       "info --scene {dir}/s.yaml", 2, "unknown point cloud format '.las' (expected .ply, .pcd or .xyz)"},
      {"cloud compressed PCD",
       {{"s.yaml", cloudScene("c.pcd")},
        {"c.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA binary_compressed\n"}},
       "info --scene {dir}/s.yaml", 2, "binary_compressed' is not supported"},
      {"cloud negative radius", {{"s.yaml", cloudScene("c.xyz", ", radius: -0.01")}, {"c.xyz", "0.5 0 0.2\n"}},
       "info --scene {dir}/s.yaml", 2, "pointcloud radius must be >= 0"},
      {"cloud with a mass",
       {{"s.yaml", "robot: {assets}/robots/rv2fq/rv2fq.urdf\nobstacles:\n  - name: scan\n    mass: 1\n"
                   "    pointcloud: {file: c.xyz}\n"},
        {"c.xyz", "0.5 0 0.2\n"}},
       "info --scene {dir}/s.yaml", 2, "a pointcloud is static; it cannot have a mass"},
      {"cloud with method lp", {{"s.yaml", cloudScene("c.xyz")}, {"c.xyz", "0.5 0 0.2\n"}},
       check + "--scene {dir}/s.yaml --trajectory {assets}/trajectories/scene1.csv --method lp", 2,
       "method lp needs solid obstacles; obstacle 'scan' is a point cloud"},
      {"cloud with method link-points", {{"s.yaml", cloudScene("c.xyz")}, {"c.xyz", "0.5 0 0.2\n"}},
       "check --json {dir}/out.json --scene {dir}/s.yaml --trajectory {assets}/trajectories/scene1.csv "
       "--method link-points", 2, "method link-points needs solid obstacles"},
      {"cloud in validate", {{"s.yaml", cloudScene("c.xyz")}, {"c.xyz", "0.5 0 0.2\n"}},
       "validate --scene {dir}/s.yaml --configs 10 --out {dir}/o", 2, "obstacle 'scan' is a point cloud", {"o"}},
      {"cloud with --dynamics", {{"s.yaml", cloudScene("c.xyz")}, {"c.xyz", "0.5 0 0.2\n"}},
       "run --quiet --no-render --dynamics --scene {dir}/s.yaml --trajectory {assets}/trajectories/scene1.csv "
       "--out {dir}/o", 2, "physics needs solid obstacles", {"o"}},
      // ---- trajectory / configuration CSV ----
      {"csv truncated row", {{"t.csv", std::string(kCsvHeader) + "0,0,0.2,0,0,0\n0,0,0."}}, traj,
       2, "{dir}/t.csv:3: row has 3 values"},
      {"csv wrong type", {{"t.csv", std::string(kCsvHeader) + "0,0,abc,0,0,0\n"}}, traj, 2,
       "'abc' in column 3 is not a number"},
      {"csv NaN", {{"t.csv", std::string(kCsvHeader) + "nan,0,0.2,0,0,0\n"}}, traj, 2,
       "not finite"},
      {"csv inf", {{"t.csv", std::string(kCsvHeader) + "0,inf,0.2,0,0,0\n"}}, traj, 2,
       "not finite"},
      {"csv huge value", {{"t.csv", std::string(kCsvHeader) + "1e308,0,0.2,0,0,0\n"}}, traj, 2,
       "is outside"},
      {"csv out of range number", {{"t.csv", std::string(kCsvHeader) + "1e999,0,0.2,0,0,0\n"}},
       traj, 2, "not a number"},
      {"csv unknown joint", {{"t.csv", "j1,j2,j3,j4,j5,j7\n0,0,0.2,0,0,0\n"}}, traj, 2,
       "'j7' is not an actuated joint"},
      // Regression (fuzz_trajectory, issue 16 campaign): with two time columns the first was
      // stored as a joint of dof index -1 (UBSan; an out-of-bounds write in a release build).
      {"csv two time columns", {{"t.csv", "time,t,j1,j2,j3,j4,j5,j6\n0,0,0,0,0.2,0,0,0\n"}}, traj,
       2, "{dir}/t.csv:1: column 't' is a second time column"},
      {"csv empty file", {{"t.csv", ""}}, traj, 2, "empty file"},
      {"csv header only", {{"t.csv", kCsvHeader}}, traj, 2, "no configurations"},
      {"csv missing file", {}, traj, 2, "cannot open trajectory file"},
      {"csv configs and trajectory both", {{"t.csv", std::string(kCsvHeader) + "0,0,0.2,0,0,0\n"}},
       traj + " --configs {dir}/t.csv", 2, "not both"},
      // ---- command line values ----
      {"cli NaN margin", {}, check + "--margin nan", 2, "margin"},
      {"cli unknown method", {}, check + "--method magic", 2, "magic"},
      {"cli repeat zero", {}, check + "--repeat 0", 2, "--repeat"},
      {"cli NaN rate", {}, "run --quiet --no-render --rate nan --out {dir}/o", 2,
       "--rate: must be a finite rate > 0", {"o"}},
      {"cli infinite waypoint dt", {}, "run --quiet --no-render --waypoint-dt inf --out {dir}/o", 2,
       "--waypoint-dt: must be a finite time > 0", {"o"}},
      {"cli unknown backend", {}, check + "--backend tpu", 2, "--backend: 'tpu' is not cpu, gpu or auto"},
      {"cli gpu backend with method lp", {}, check + "--method lp --backend gpu", 2,
       "only methods exact and points run on the GPU"},
      {"cli points-gpu with backend cpu", {}, check + "--method points-gpu --backend cpu", 2,
       "cannot be combined with --backend cpu"},
      // ---- outputs ----
      {"output under a regular file", {}, "check --quiet --json /etc/passwd/out.json", 2,
       "/etc/passwd/out.json: output directory is not a directory", {}},
      {"output directory missing", {}, "check --quiet --json {dir}/no/such/dir/out.json", 2,
       "output directory does not exist", {"no"}},
      {"output unwritable (/proc)", {}, "check --quiet --json /proc/manipcd_out.json", 2,
       "/proc/manipcd_out.json: cannot write", {}},
      {"output path is a directory", {{"out.json/keep", "x"}}, "check --quiet --json {dir}/out.json",
       2, "{dir}/out.json: cannot rename into place", {}},
  };
}

// Built once: some rows hold megabytes (a 200,000-level nesting, a 100,000-link chain), and the
// test names call this once per row (ctest's test discovery has a 5 s limit).
const std::vector<Row>& rows() {
  static const std::vector<Row> kRows = makeRows();
  return kRows;
}

class BadInputs : public ::testing::TestWithParam<std::size_t> {};

TEST_P(BadInputs, OneLineErrorExitCodeAndNoOutput) {
  const Row row = rows()[GetParam()];
  const fs::path dir = test::freshDir("bad_" + std::to_string(GetParam()));
  for (const auto& [name, text] : row.files) {
    const fs::path p = dir / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << substitute(text, dir);
  }
  const fs::path logs = dir / ".logs";
  fs::create_directories(logs);
  const CliRun r = runCli(substitute(row.args, dir), logs);
  SCOPED_TRACE(std::string(row.name) + ": " + substitute(row.args, dir));
  EXPECT_EQ(r.code, row.exit_code) << r.err;
  const std::string message = substitute(row.message, dir);
  EXPECT_NE(r.err.find(message), std::string::npos) << "expected '" << message << "' in: " << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not exactly one line: " << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  for (const std::string& name : row.must_not_exist)
    EXPECT_FALSE(fs::exists(dir / name)) << name << " was left behind";
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadInputs, ::testing::Range<std::size_t>(0, rows().size()),
                         [](const ::testing::TestParamInfo<std::size_t>& param_info) {
                           std::string name = std::to_string(param_info.param) + "_";
                           for (const char* c = rows()[param_info.param].name; *c; ++c)
                             name += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
                           return name;
                         });

fs::path freshDir(const std::string& tag) { return test::freshDir("out_" + tag); }

// Collada stays supported (robot descriptions ship .dae meshes): the same file as the Collada row
// above with a well-formed index list loads, so that row's rejection is the index check alone.
TEST(BadInputsContrast, WellFormedColladaLoads) {
  const fs::path dir = freshDir("collada");
  std::ofstream(dir / "m.dae") << kColladaHead << "<p>0 2 1 0 1 3 0 3 2 1 2 3</p>" << kColladaTail;
  std::ofstream(dir / "s.yaml") << "robot: " MANIPCD_TEST_ASSETS_DIR "/robots/rv2fq/rv2fq.urdf\n"
                                << meshScene("m.dae", true);
  const CliRun r = runCli("info --scene " + (dir / "s.yaml").string(), dir);
  EXPECT_EQ(r.code, 0) << r.err;
  // A tetrahedron: declared convex, and its hull has four planes.
  const std::string out = slurp(dir / "stdout.txt");
  EXPECT_NE(out.find("convex    4 planes"), std::string::npos) << out;
  fs::remove_all(dir);
}

// Rerunning over an existing output directory replaces the file whole and leaves nothing else.
TEST(OutputFiles, RerunOverExistingOutputReplacesIt) {
  const fs::path dir = freshDir("rerun");
  const fs::path json = dir / "out.json";
  std::ofstream(json) << std::string(1 << 20, 'x');  // longer than the real output
  for (int run = 0; run < 2; ++run) {
    const CliRun r = runCli("check --quiet --scene scene1 --json " + json.string(), dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string text = slurp(json);
    ASSERT_FALSE(text.empty());
    EXPECT_EQ(text.front(), '{');
    EXPECT_EQ(text.substr(text.size() - 2), "}\n");
    EXPECT_EQ(text.find('x' + std::string(16, 'x')), std::string::npos);
  }
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
    ++entries;
  }
  EXPECT_EQ(entries, 3u);  // out.json, stdout.txt, stderr.txt
  fs::remove_all(dir);
}

// A run killed part-way leaves the previous output as it was: the file is only ever replaced by
// a rename of a complete temporary.
TEST(OutputFiles, KilledRunLeavesPreviousOutputIntact) {
  const fs::path dir = freshDir("killed");
  const fs::path json = dir / "out.json";
  const std::string before = "{\"previous\": true}\n";
  std::ofstream(json) << before;
  // Long enough to be killed mid-run: every configuration timed many times.
  // `kill` succeeds only on a process still running; `wait` then reports 128 + SIGKILL.
  const std::string cmd = std::string(MANIPCD_CLI) + " check --quiet --scene scene2 --repeat 100000 --json " +
                          json.string() +
                          " >/dev/null 2>&1 & pid=$!; sleep 1; kill -9 $pid && echo killed; wait $pid; "
                          "echo status=$?";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string said;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) said += buf;
  pclose(p);
  ASSERT_NE(said.find("killed"), std::string::npos) << "the run ended before it was killed: " << said;
  EXPECT_NE(said.find("status=137"), std::string::npos) << said;
  EXPECT_EQ(slurp(json), before);
  std::size_t entries = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "out.json") << "left behind";
  }
  EXPECT_EQ(entries, 1u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace manipcd
