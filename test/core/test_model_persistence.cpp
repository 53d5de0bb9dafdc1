// Persistence of the background model: round trip, every kind of bad file, and a kill during a save.
#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <glob.h>
#include <iterator>
#include <thread>

#include <gtest/gtest.h>

#include "livox_surveillance/background_model.h"
#include "temp_dir.h"

using namespace livox_surveillance;
using livox_surveillance_test::TempDir;

namespace
{

// A model with some learned pixels whose content depends on `seed`.
void train(BackgroundModel* m, int seed, int pixels)
{
  double t = 0.0;
  for (int f = 0; f < 30; ++f)
  {
    m->advanceClock(t += 0.1);
    for (int p = 0; p < pixels; ++p)
    {
      const float r = 5.f + static_cast<float>((p * 7 + seed * 13 + f % 3) % 40);
      m->update(p, &r, 1);
    }
  }
}

size_t fileSize(const std::string& path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? static_cast<size_t>(st.st_size) : 0;
}

std::vector<std::string> matching(const std::string& pattern)
{
  glob_t g;
  std::vector<std::string> out;
  if (::glob(pattern.c_str(), 0, nullptr, &g) == 0)
    for (size_t i = 0; i < g.gl_pathc; ++i)
      out.push_back(g.gl_pathv[i]);
  ::globfree(&g);
  return out;
}

const LatticeSpec kLattice = makeLattice("t", 30.0, 30.0, 120, 100);
}  // namespace

TEST(ModelPersistence, RoundTripIsExact)
{
  const TempDir tmp("livox_mog_test");
  const std::string dir = tmp.path(), path = dir + "/model.bin";
  BackgroundModel a(kLattice, BackgroundModelConfig()), b(kLattice, BackgroundModelConfig());
  train(&a, 1, 5000);
  ASSERT_EQ(a.save(path), "");
  // 96-byte header, the arrays, the 8-byte checksum.
  EXPECT_EQ(fileSize(path), sizeof(uint64_t) + 96 + a.pixelCount() * BackgroundModel::bytesPerPixel());
  EXPECT_EQ(b.load(path), "");
  EXPECT_TRUE(a == b);
  EXPECT_TRUE(matching(dir + "/*.tmp.*").empty());
  // What the model derives from the components (the background set's size, kept per pixel) comes
  // back with them: the loaded model labels as the saved one did.
  int counted = 0;
  for (int p = 0; p < a.pixelCount(); ++p)
  {
    ASSERT_EQ(b.backgroundCount(p), a.backgroundCount(p)) << "pixel " << p;
    counted += a.backgroundCount(p) > 0;
    for (float d : {5.f, 12.5f, 30.f})
      ASSERT_EQ(b.evidence(p, d), a.evidence(p, d)) << "pixel " << p << " at " << d << " m";
  }
  EXPECT_EQ(counted, 5000);
}

// A link planted at the temporary name (a shared folder, another user) must not redirect the
// save into the file it points at.
TEST(ModelPersistence, SaveNeverWritesThroughALinkAtItsTemporaryName)
{
  const TempDir tmp("livox_mog_test");
  const std::string path = tmp.path() + "/model.bin", victim = tmp.path() + "/victim.txt";
  std::ofstream(victim) << "keep me";
  ASSERT_EQ(::symlink(victim.c_str(), (path + ".tmp." + std::to_string(::getpid())).c_str()), 0);
  BackgroundModel a(kLattice, BackgroundModelConfig()), b(kLattice, BackgroundModelConfig());
  train(&a, 1, 2000);
  ASSERT_EQ(a.save(path), "");
  std::ifstream in(victim);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(text == "keep me") << "the file behind the link now holds " << text.size() << " bytes";
  EXPECT_EQ(b.load(path), "");
  EXPECT_TRUE(a == b);
  EXPECT_TRUE(matching(tmp.path() + "/*.tmp.*").empty());
}

TEST(ModelPersistence, MissingFileStartsFresh)
{
  BackgroundModel m(kLattice, BackgroundModelConfig());
  train(&m, 1, 100);
  const TempDir tmp("livox_mog_test");
  const std::string msg = m.load(tmp.file("none.bin"));
  EXPECT_NE(msg.find("no background model"), std::string::npos) << msg;
  EXPECT_EQ(m.coverage(), 0.0);
}

struct BadFileCase
{
  const char* name;
  const char* expect;
  void (*damage)(const std::string& path);
};

class ModelPersistenceBadFile : public testing::TestWithParam<BadFileCase>
{
};

TEST_P(ModelPersistenceBadFile, GivesAClearMessageKeepsTheFileAsideAndStartsFresh)
{
  const TempDir tmp("livox_mog_test");
  const std::string dir = tmp.path(), path = dir + "/model.bin";
  BackgroundModel a(kLattice, BackgroundModelConfig());
  train(&a, 2, 3000);
  ASSERT_EQ(a.save(path), "");
  GetParam().damage(path);
  BackgroundModel b(kLattice, BackgroundModelConfig());
  train(&b, 3, 10);
  const std::string msg = b.load(path);
  EXPECT_NE(msg.find(GetParam().expect), std::string::npos) << msg;
  EXPECT_NE(msg.find("starting a fresh model"), std::string::npos) << msg;
  EXPECT_EQ(b.coverage(), 0.0);
  EXPECT_EQ(b.clock(), 0.0);
  EXPECT_FALSE(std::ifstream(path).good()) << "the bad file is still under its name";
  EXPECT_EQ(matching(path + ".bad-*").size(), 1u);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ModelPersistenceBadFile,
    testing::Values(
        BadFileCase{"truncated_header", "truncated", [](const std::string& p) { ::truncate(p.c_str(), 50); }},
        BadFileCase{"truncated_data", "truncated",
                    [](const std::string& p) { ::truncate(p.c_str(), fileSize(p) - 1000); }},
        BadFileCase{"flipped_byte", "checksum",
                    [](const std::string& p) {
                      std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
                      f.seekp(fileSize(p) / 2);
                      f.put('\x5a');
                    }},
        BadFileCase{"not_a_model", "bad magic",
                    [](const std::string& p) { std::ofstream(p) << "hello, I am a text file\n" << std::string(500, 'x'); }},
        BadFileCase{"other_version", "format version 99",
                    [](const std::string& p) {
                      std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
                      f.seekp(8);
                      const uint32_t v = 99;
                      f.write(reinterpret_cast<const char*>(&v), 4);
                    }},
        BadFileCase{"other_lattice", "another lattice",
                    [](const std::string& p) {
                      BackgroundModel other(makeLattice("o", 30.0, 30.0, 100, 100), BackgroundModelConfig());
                      ASSERT_EQ(other.save(p), "");
                    }},
        BadFileCase{"trailing_bytes", "trailing",
                    [](const std::string& p) { std::ofstream(p, std::ios::app | std::ios::binary) << "extra"; }}),
    [](const testing::TestParamInfo<BadFileCase>& i) { return std::string(i.param.name); });

TEST(ModelPersistence, KillDuringSaveLeavesThePreviousModelIntact)
{
  // An Avia-sized model (~31 MB) takes long enough to write that the child can be killed while
  // its temporary file is half written.
  const LatticeSpec avia = latticePreset("avia");
  const TempDir tmp("livox_mog_test");
  const std::string dir = tmp.path(), path = dir + "/model.bin";
  BackgroundModel previous(avia, BackgroundModelConfig());
  train(&previous, 4, 20000);
  ASSERT_EQ(previous.save(path), "");
  const size_t full = fileSize(path);

  int killed_mid_write = 0;
  for (int attempt = 0; attempt < 20 && killed_mid_write < 3; ++attempt)
  {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0)
    {
      BackgroundModel next(avia, BackgroundModelConfig());
      train(&next, 5 + attempt, 20000);
      for (;;)
        next.save(path);  // until killed
    }
    // Wait until the child's temporary file exists and is partly written, then kill it.
    const std::string tmp = path + ".tmp." + std::to_string(child);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    size_t size = 0;
    while (std::chrono::steady_clock::now() < deadline)
    {
      size = fileSize(tmp);
      if (size > 0 && size < full)
        break;
    }
    ::kill(child, SIGKILL);
    ::waitpid(child, nullptr, 0);
    const size_t left = fileSize(tmp);
    if (left > 0 && left < full)
      ++killed_mid_write;
    ::unlink(tmp.c_str());
    // Whatever the moment of the kill, the file under the real name is a complete model: the
    // previous one, or (when a save had completed) a complete newer one.
    BackgroundModel loaded(avia, BackgroundModelConfig());
    const std::string msg = loaded.load(path);
    ASSERT_EQ(msg, "") << "attempt " << attempt;
    EXPECT_EQ(fileSize(path), full);
    if (loaded == previous)
      continue;
    // A completed newer save replaced it: make it the new "previous" for the next round.
    previous = loaded;
  }
  EXPECT_GE(killed_mid_write, 3) << "the child was never caught in the middle of a write";
}

namespace
{
// Runs @p body in a child process (limits and mounts stay there) and returns what it wrote to
// the pipe: the error message of the save it made.
std::string inChild(const std::function<std::string()>& body)
{
  int fds[2];
  if (::pipe(fds) != 0)
    return "pipe failed";
  const pid_t pid = ::fork();
  if (pid == 0)
  {
    ::close(fds[0]);
    const std::string out = body();
    if (::write(fds[1], out.data(), out.size()) < 0)
      ::_exit(3);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string got;
  char buf[512];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0)
    got.append(buf, static_cast<size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return "child failed with status " + std::to_string(status) + ": " + got;
  return got;
}

std::string readAll(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A private mount namespace with a tmpfs over @p dir (root only; false when not permitted).
bool privateTmpfs(const std::string& dir, const std::string& options)
{
  return ::unshare(CLONE_NEWNS) == 0 && ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) == 0 &&
         ::mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) == 0;
}
}  // namespace

// A full disk: the save fails with the system's reason, the previous model stays, whole, under
// its name, and no temporary file is left. As root (CI) a real tmpfs that is too small, in a mount
// namespace of the test's own; otherwise a file-size limit (ulimit -f) that stops the write alike.
TEST(ModelPersistence, SaveToAFullDiskFailsClearlyAndKeepsThePreviousFile)
{
  TempDir dir("livox_full_disk");
  const std::string path = dir.path() + "/model.bin";
  BackgroundModel old_model(kLattice, BackgroundModelConfig()), new_model(kLattice, BackgroundModelConfig());
  train(&old_model, 1, 3000);
  train(&new_model, 2, 6000);
  ASSERT_EQ(old_model.save(path), "");
  const std::string before = readAll(path);
  const size_t size = before.size();
  ASSERT_GT(size, 4096u);

  const std::string err = inChild([&]() -> std::string {
    if (privateTmpfs(dir.path(), "size=" + std::to_string(size + size / 2)))
    {
      // The tmpfs hides the folder's file: put the previous model on it, then save over it.
      const std::string e = old_model.save(path);
      if (!e.empty())
        return "setup: " + e;
      return "tmpfs:" + new_model.save(path) + "|" + (readAll(path) == before ? "intact" : "changed") + "|" +
             std::to_string(matching(path + ".tmp.*").size());
    }
    ::signal(SIGXFSZ, SIG_IGN);  // the write fails with EFBIG instead of the process being killed
    struct rlimit limit = {static_cast<rlim_t>(size / 2), static_cast<rlim_t>(size / 2)};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    return "rlimit:" + new_model.save(path) + "|" + (readAll(path) == before ? "intact" : "changed") + "|" +
           std::to_string(matching(path + ".tmp.*").size());
  });
  const bool tmpfs = err.rfind("tmpfs:", 0) == 0;
  ASSERT_TRUE(tmpfs || err.rfind("rlimit:", 0) == 0) << err;
  std::printf("full disk simulated by %s: %s\n", tmpfs ? "a too small tmpfs" : "RLIMIT_FSIZE", err.c_str());
  EXPECT_NE(err.find("cannot write " + path + ".tmp."), std::string::npos) << err;
  EXPECT_NE(err.find(tmpfs ? "No space left on device" : "File too large"), std::string::npos) << err;
  EXPECT_NE(err.find("|intact|0"), std::string::npos) << err;
  // Outside the child the folder's own file was never touched.
  EXPECT_EQ(readAll(path), before);
  BackgroundModel back(kLattice, BackgroundModelConfig());
  EXPECT_EQ(back.load(path), "");
}

// A read-only folder: the save fails naming the temporary file and the reason, the previous
// model is intact. Root ignores permissions, so as root the folder is a tmpfs remounted read-only
// in a private mount namespace; otherwise the folder is made 0555.
TEST(ModelPersistence, SaveToAReadOnlyFolderFailsClearlyAndKeepsThePreviousFile)
{
  TempDir dir("livox_read_only");
  const std::string sub = dir.path() + "/models";
  ASSERT_EQ(::mkdir(sub.c_str(), 0755), 0);
  const std::string path = sub + "/model.bin";
  BackgroundModel old_model(kLattice, BackgroundModelConfig()), new_model(kLattice, BackgroundModelConfig());
  train(&old_model, 1, 3000);
  train(&new_model, 2, 6000);
  ASSERT_EQ(old_model.save(path), "");
  const std::string before = readAll(path);

  const std::string err = inChild([&]() -> std::string {
    if (privateTmpfs(sub, "size=16m"))
    {
      const std::string e = old_model.save(path);
      if (!e.empty())
        return "setup: " + e;
      if (::mount(nullptr, sub.c_str(), nullptr, MS_REMOUNT | MS_RDONLY, nullptr) != 0)
        return "setup: remount read-only failed";
      return "mount:" + new_model.save(path) + "|" + (readAll(path) == before ? "intact" : "changed");
    }
    if (::geteuid() == 0)
      return "skip";
    ::chmod(sub.c_str(), 0555);
    const std::string e = new_model.save(path);
    ::chmod(sub.c_str(), 0755);
    return "chmod:" + e + "|" + (readAll(path) == before ? "intact" : "changed");
  });
  if (err == "skip")
    GTEST_SKIP() << "root, but no private tmpfs could be mounted (no CAP_SYS_ADMIN, or a chroot whose / is no "
                    "mount point): a read-only folder cannot be made here (chmod does not stop root)";
  const bool mounted = err.rfind("mount:", 0) == 0;
  ASSERT_TRUE(mounted || err.rfind("chmod:", 0) == 0) << err;
  EXPECT_NE(err.find("cannot create " + path + ".tmp."), std::string::npos) << err;
  EXPECT_NE(err.find(mounted ? "Read-only file system" : "Permission denied"), std::string::npos) << err;
  EXPECT_NE(err.find("|intact"), std::string::npos) << err;
  EXPECT_EQ(readAll(path), before);
}
