// Tests of scene files: the shipped scenes load, paths move as written, bad files fail clearly.
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "temp_dir.h"

#include "livox_surveillance/scene.h"

using namespace livox_surveillance;

namespace
{
std::string writeScene(const std::string& name, const std::string& text)
{
  const std::string path = livox_surveillance_test::scratchDir() + "/" + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

const char* kHeader =
    "name: t\n"                  // line 1
    "sensor:\n"                  // line 2
    "  position: [0, 0, 1.5]\n"  // line 3
    "objects:\n";                // line 4

// Loads a scene that must fail; returns the message.
std::string failure(const std::string& name, const std::string& objects)
{
  const std::string path = writeScene(name, kHeader + objects);
  try
  {
    loadScene(path);
  }
  catch (const SceneError& e)
  {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << "message does not name the file: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << name << ": a bad scene was accepted";
  return "";
}

bool has(const std::string& msg, const std::string& part)
{
  return msg.find(part) != std::string::npos;
}
}  // namespace

TEST(Scene, ShippedScenesLoad)
{
  for (const char* name : {"courtyard", "city_center", "street"})
  {
    const Scene s = loadScene(std::string(LIVOX_PACKAGE_DIR) + "/scenes/" + name + ".yaml");
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.sensor, "avia");
    EXPECT_GT(s.objects.size(), 10u);
  }
  const Scene c = loadScene(std::string(LIVOX_PACKAGE_DIR) + "/scenes/courtyard.yaml");
  // The issue asks for 5-7 walking pedestrians in the courtyard.
  EXPECT_GE(c.dynamicCount(), 5);
  EXPECT_LE(c.dynamicCount(), 7);
  int instance = 0;
  for (const SceneObject& o : c.objects)
    if (o.dynamic)
      EXPECT_EQ(o.instance, ++instance) << o.name;
    else
      EXPECT_EQ(o.instance, 0) << o.name;
}

TEST(Scene, CourtyardStopperStandsStillFor20Seconds)
{
  const Scene c = loadScene(std::string(LIVOX_PACKAGE_DIR) + "/scenes/courtyard.yaml");
  const SceneObject* stopper = nullptr;
  for (const SceneObject& o : c.objects)
    if (o.name == "ped_stopper")
      stopper = &o;
  ASSERT_NE(stopper, nullptr);
  // Walk the timeline at 10 Hz and find the longest still stretch.
  double longest = 0, still = 0;
  ObjectPose prev = objectPose(*stopper, 0.0);
  for (double t = 0.1; t < 120.0; t += 0.1)
  {
    const ObjectPose p = objectPose(*stopper, t);
    still = (p.position - prev.position).norm() < 1e-9 ? still + 0.1 : 0.0;
    longest = std::max(longest, still);
    prev = p;
  }
  EXPECT_NEAR(longest, 20.0, 0.15);
}

TEST(Scene, PathTimingSpeedsPausesAndLoop)
{
  const std::string path = writeScene("path", std::string(kHeader) +
                                                  "  - name: walker\n"
                                                  "    dynamic: true\n"
                                                  "    shape: sphere\n"
                                                  "    radius: 0.5\n"
                                                  "    reflectivity: 0.3\n"
                                                  "    path:\n"
                                                  "      loop: true\n"
                                                  "      start_time: 1.0\n"
                                                  "      waypoints:\n"
                                                  "        - {position: [0, 0, 0], speed: 2.0}\n"
                                                  "        - {position: [10, 0, 0], pause: 3.0, speed: 5.0}\n");
  const Scene s = loadScene(path);
  const SceneObject& o = s.objects[0];
  EXPECT_NEAR(pathDuration(o), 5.0 + 3.0 + 2.0, 1e-9);
  EXPECT_NEAR(objectPose(o, 0.5).position.x(), 0.0, 1e-9);  // waiting for its start
  EXPECT_NEAR(objectPose(o, 3.5).position.x(), 5.0, 1e-9);  // 2.5 s at 2 m/s
  EXPECT_TRUE(objectPose(o, 3.5).moving);
  EXPECT_NEAR(objectPose(o, 3.5).yaw, 0.0, 1e-9);
  EXPECT_NEAR(objectPose(o, 7.0).position.x(), 10.0, 1e-9);  // pausing
  EXPECT_FALSE(objectPose(o, 7.0).moving);
  EXPECT_NEAR(objectPose(o, 10.0).position.x(), 5.0, 1e-9);  // 1 s back at 5 m/s
  EXPECT_NEAR(std::abs(objectPose(o, 10.0).yaw), M_PI, 1e-9);
  EXPECT_NEAR(objectPose(o, 13.5).position.x(), 5.0, 1e-9);  // looped: same as t = 3.5
}

TEST(Scene, SignedDistances)
{
  Part box;
  box.shape = Shape::kBox;
  box.size = Eigen::Vector3d(2, 4, 6);
  EXPECT_NEAR(partSignedDistance(box, Eigen::Vector3d(2, 0, 0)), 1.0, 1e-12);
  EXPECT_NEAR(partSignedDistance(box, Eigen::Vector3d(0, 0, 0)), -1.0, 1e-12);
  Part cyl;
  cyl.shape = Shape::kCylinder;
  cyl.size = Eigen::Vector3d(1, 1, 2);
  EXPECT_NEAR(partSignedDistance(cyl, Eigen::Vector3d(0, 3, 0)), 2.0, 1e-12);
  EXPECT_NEAR(partSignedDistance(cyl, Eigen::Vector3d(0, 0, 3)), 2.0, 1e-12);
  Part ell;
  ell.shape = Shape::kEllipsoid;
  ell.size = Eigen::Vector3d(1, 2, 3);
  EXPECT_NEAR(partSignedDistance(ell, Eigen::Vector3d(0, 2, 0)), 0.0, 1e-12);
}

TEST(BadScene, UnreadablePath)
{
  const std::string path = livox_surveillance_test::scratchDir() + "/no/such/scene.yaml";
  try
  {
    loadScene(path);
    FAIL() << "a missing file was accepted";
  }
  catch (const SceneError& e)
  {
    EXPECT_TRUE(has(e.what(), path)) << e.what();
    EXPECT_TRUE(has(e.what(), "cannot read")) << e.what();
  }
}

TEST(BadScene, MissingKeyNamesKeyAndLine)
{
  const std::string msg = failure("missing", "  - name: wall\n"            // line 5
                                             "    shape: box\n"            // line 6
                                             "    position: [1, 2, 3]\n"   // line 7
                                             "    reflectivity: 0.2\n");  // no size
  EXPECT_TRUE(has(msg, ":5:")) << msg;
  EXPECT_TRUE(has(msg, "objects[0].size")) << msg;
  EXPECT_TRUE(has(msg, "missing")) << msg;
  const std::string refl = failure("missing_refl", "  - {name: wall, shape: sphere, radius: 1, position: [1, 2, 3]}\n");
  EXPECT_TRUE(has(refl, "objects[0].reflectivity")) << refl;
  const std::string top = writeScene("no_objects", "name: t\nsensor:\n  position: [0, 0, 1]\n");
  try
  {
    loadScene(top);
    FAIL();
  }
  catch (const SceneError& e)
  {
    EXPECT_TRUE(has(e.what(), "key 'objects'")) << e.what();
    EXPECT_TRUE(has(e.what(), ":1:")) << e.what();
  }
}

TEST(BadScene, NegativeSizeNamesKeyAndLine)
{
  const std::string msg = failure("negative", "  - name: wall\n"                      // line 5
                                              "    shape: box\n"                      // line 6
                                              "    size: [1, -2, 3]\n"                // line 7
                                              "    position: [1, 2, 3]\n"
                                              "    reflectivity: 0.2\n");
  EXPECT_TRUE(has(msg, ":7:")) << msg;
  EXPECT_TRUE(has(msg, "objects[0].size[1]")) << msg;
  EXPECT_TRUE(has(msg, "negative")) << msg;
  const std::string radius = failure("negative_radius", "  - name: pole\n"
                                                        "    shape: cylinder\n"
                                                        "    height: 3\n"
                                                        "    radius: -0.1\n"  // line 8
                                                        "    position: [1, 2, 3]\n"
                                                        "    reflectivity: 0.2\n");
  EXPECT_TRUE(has(radius, ":8:")) << radius;
  EXPECT_TRUE(has(radius, "objects[0].radius")) << radius;
}

TEST(BadScene, UnknownPrimitiveNamesKeyAndLine)
{
  const std::string msg = failure("unknown", "  - {name: ok, shape: sphere, radius: 1, position: [5, 0, 1], reflectivity: 0.2}\n"
                                             "  - name: blob\n"               // line 6
                                             "    shape: torus\n"             // line 7
                                             "    position: [1, 2, 3]\n"
                                             "    reflectivity: 0.2\n");
  EXPECT_TRUE(has(msg, ":7:")) << msg;
  EXPECT_TRUE(has(msg, "objects[1].shape")) << msg;
  EXPECT_TRUE(has(msg, "torus")) << msg;
}

TEST(BadScene, OtherMistakes)
{
  // A typo in a key, a reflectivity above 1, a path on a static object, invalid YAML.
  EXPECT_TRUE(has(failure("typo", "  - {name: a, shape: sphere, radius: 1, positon: [5, 0, 1], reflectivity: 0.2}\n"),
                  "objects[0].positon"));
  EXPECT_TRUE(has(failure("refl", "  - {name: a, shape: sphere, radius: 1, position: [5, 0, 1], reflectivity: 2}\n"),
                  "objects[0].reflectivity"));
  EXPECT_TRUE(has(failure("static_path", "  - name: a\n    shape: sphere\n    radius: 1\n    reflectivity: 0.2\n"
                                         "    path:\n      waypoints: [{position: [0, 0, 0]}, {position: [1, 0, 0]}]\n"),
                  "dynamic"));
  EXPECT_TRUE(has(failure("yaml", "  - {name: a, shape: [\n"), "not valid YAML"));
  EXPECT_TRUE(has(failure("dup", "  - {name: a, shape: sphere, radius: 1, position: [5, 0, 1], reflectivity: 0.2}\n"
                                 "  - {name: a, shape: sphere, radius: 1, position: [9, 0, 1], reflectivity: 0.2}\n"),
                  "duplicate"));
}
