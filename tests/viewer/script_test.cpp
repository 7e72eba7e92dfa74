// Scripts: parsing (with clear errors) and running against a fake viewer: waits wait, actions
// act in order, a failing command or a timeout ends the script with exit code 3.
#include <gtest/gtest.h>

#include "viewer/script.h"

namespace paprsek::viewer {
namespace {

TEST(Script, ParsesSemicolonsLinesAndComments) {
  const auto cmds = parseScript(
      "wait-spp 4; orbit 10 -5\n# a comment; orbit 1 1\nkey shift+e\n"
      "screenshot out dir/a b.png ;quit");
  ASSERT_EQ(cmds.size(), 5u);
  EXPECT_EQ(cmds[0].name, "wait-spp");
  EXPECT_EQ(cmds[1].args, (std::vector<std::string>{"10", "-5"}));
  EXPECT_EQ(cmds[2].name, "key");
  EXPECT_EQ(cmds[3].args, (std::vector<std::string>{"out dir/a b.png"}));
  EXPECT_EQ(cmds[4].index, 5);
}

TEST(Script, RejectsBadCommandsNamingThem) {
  auto message = [](const char* text) {
    try {
      parseScript(text);
    } catch (const ScriptError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("wait-spp 2; jump 3").find("script command 2 'jump 3': unknown command"),
            std::string::npos);
  EXPECT_NE(message("orbit 10").find("orbit needs 2 arguments (DX DY)"), std::string::npos);
  EXPECT_NE(message("orbit 10 x").find("'x' is not a number"), std::string::npos);
  EXPECT_NE(message("key alt+q").find("is not a key"), std::string::npos);
  EXPECT_NE(message("screenshot").find("screenshot needs FILE.png"), std::string::npos);
}

struct FakeHost : ScriptHost {
  SessionStats st;
  int shown = -1;
  uint64_t frames = 0;
  int snapshots = 0, screenshots = 0;
  int exitCode = -1;
  std::vector<std::string> calls, logs;
  SessionStats stats() override { return st; }
  int shownSpp() override { return shown; }
  bool showsCurrentEpoch() override { return shown >= 0; }
  bool busy() override { return false; }
  std::string direct = "mis";
  std::string renderedSetting(const std::string& k) override { return k == "direct" ? direct : ""; }
  uint64_t framesDrawn() override { return frames; }
  int pendingSnapshots() override { return snapshots; }
  int pendingScreenshots() override { return screenshots; }
  void orbit(float dx, float dy) override {
    calls.push_back("orbit " + std::to_string(int(dx)) + " " + std::to_string(int(dy)));
  }
  void pan(float, float) override { calls.push_back("pan"); }
  void dolly(float) override { calls.push_back("dolly"); }
  void press(const KeyChord& c) override { calls.push_back("key " + chordLabel(c)); }
  std::string set(const std::string& k, const std::string& v) override {
    calls.push_back("set " + k + "=" + v);
    return k == "bogus" ? "unknown setting 'bogus'" : "";
  }
  std::string view(const std::string& v) override {
    calls.push_back("view " + v);
    return "";
  }
  void exposure(float) override { calls.push_back("exposure"); }
  std::string loadReference(const std::string&) override { return ""; }
  std::string open(const std::string&) override { return ""; }
  void snapshot() override {
    calls.push_back("snapshot");
    ++snapshots;
  }
  void screenshot(const std::string& p) override {
    calls.push_back("screenshot " + p);
    ++screenshots;
  }
  bool abIsOn = false;
  double split = 0.5;
  SessionStats abSt[2];
  int abShown[2] = {-1, -1};
  std::string bDirect = "mis";
  std::string ab(bool on) override {
    calls.push_back(on ? "ab on" : "ab off");
    abIsOn = on;
    return "";
  }
  std::string abSet(const std::string& k, const std::string& v) override {
    calls.push_back("ab-set " + k + "=" + v);
    return k == "width" ? "B renders at A's resolution" : "";
  }
  std::string abSplit(double f) override {
    split = f;
    calls.push_back("ab-split");
    return "";
  }
  bool abOn() override { return abIsOn; }
  SessionStats abStats(AbSide side) override { return abSt[int(side)]; }
  int abShownSpp(AbSide side) override { return abShown[int(side)]; }
  std::string abRenderedSetting(const std::string& k) override {
    return abIsOn && k == "direct" ? bDirect : "";
  }
  void log(const std::string& l) override { logs.push_back(l); }
  void quit(int code) override { exitCode = code; }
};

TEST(Script, ParsesTheAbCommandsAndRejectsBadOnes) {
  const auto cmds =
      parseScript("ab on; ab-set direct light; ab-split 0.25; wait-ab-spp 8; "
                  "wait-ab-setting direct light; ab off");
  ASSERT_EQ(cmds.size(), 6u);
  EXPECT_EQ(cmds[1].args, (std::vector<std::string>{"direct", "light"}));
  auto message = [](const char* text) {
    try {
      parseScript(text);
    } catch (const ScriptError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("ab maybe").find("'ab maybe': ab takes on or off"), std::string::npos);
  EXPECT_NE(message("ab").find("ab needs 1 argument (on|off)"), std::string::npos);
  EXPECT_NE(message("ab-split 1.5").find("not a fraction of the image width in [0, 1]"),
            std::string::npos);
  EXPECT_NE(message("ab-split x").find("'x' is not a number"), std::string::npos);
  EXPECT_NE(message("ab-set direct").find("ab-set needs 2 arguments (KEY VALUE)"),
            std::string::npos);
  EXPECT_NE(message("wait-ab-spp").find("wait-ab-spp needs 1 argument (N)"), std::string::npos);
}

TEST(Script, AbCommandsActAndWaitForBothSides) {
  ScriptRunner r(parseScript("ab on; ab-set direct light; ab-split 0.25; wait-ab-spp 4; "
                             "wait-ab-setting direct light; quit"));
  FakeHost h;
  r.step(h, 0.0);
  EXPECT_EQ(h.calls,
            (std::vector<std::string>{"ab on", "ab-set direct=light", "ab-split"}));
  EXPECT_DOUBLE_EQ(h.split, 0.25);
  h.abShown[0] = 4;
  r.step(h, 0.1);
  EXPECT_EQ(h.exitCode, -1) << "B has nothing on screen yet";
  h.abShown[1] = 2;
  h.abSt[1].spp = 2;
  r.step(h, 0.2);
  EXPECT_EQ(h.exitCode, -1) << "B has 2 spp of 4";
  h.abSt[1].finished = true;  // B reached its own spp target
  r.step(h, 0.3);
  EXPECT_EQ(h.exitCode, -1) << "B does not render direct=light yet";
  h.bDirect = "light";
  r.step(h, 0.4);
  EXPECT_EQ(h.exitCode, 0);
}

TEST(Script, AbWaitsFailWhileAbIsOffAndAbSetErrorsNameTheCommand) {
  {
    ScriptRunner r(parseScript("wait-ab-spp 4; quit"));
    FakeHost h;
    r.step(h, 0.0);
    EXPECT_EQ(h.exitCode, 3);
    ASSERT_EQ(h.logs.size(), 1u);
    EXPECT_NE(h.logs[0].find("wait-ab-spp: A/B is off (ab on first)"), std::string::npos);
  }
  {
    ScriptRunner r(parseScript("ab-set width 64; quit"));
    FakeHost h;
    r.step(h, 0.0);
    EXPECT_EQ(h.exitCode, 3);
    ASSERT_EQ(h.logs.size(), 1u);
    EXPECT_NE(h.logs[0].find("ab-set: B renders at A's resolution"), std::string::npos);
  }
}

TEST(Script, WaitsThenActsInOrder) {
  ScriptRunner r(
      parseScript("wait-spp 4; orbit 10 0; key 2; snapshot; wait-snapshots; "
                  "screenshot a.png; quit"));
  FakeHost h;
  r.step(h, 0.0);
  EXPECT_TRUE(h.calls.empty()) << "nothing is on screen yet";
  h.shown = 2;
  r.step(h, 0.1);
  EXPECT_TRUE(h.calls.empty());
  h.shown = 4;
  r.step(h, 0.2);
  EXPECT_EQ(h.calls, (std::vector<std::string>{"orbit 10 0", "key 2", "snapshot"}));
  h.snapshots = 0;
  r.step(h, 0.3);
  EXPECT_EQ(h.calls.back(), "screenshot a.png");
  r.step(h, 0.4);
  EXPECT_EQ(h.calls.size(), 4u) << "the screenshot is taken once";
  EXPECT_EQ(h.exitCode, -1) << "quit waits for the screenshot";
  h.screenshots = 0;
  r.step(h, 0.5);
  EXPECT_EQ(h.exitCode, 0);
  EXPECT_TRUE(r.done());
}

TEST(Script, WaitSppAcceptsAFinishedRenderBelowTheTarget) {
  ScriptRunner r(parseScript("wait-spp 100; quit"));
  FakeHost h;
  h.shown = 16;
  h.st.spp = 16;
  r.step(h, 0.0);
  EXPECT_EQ(h.exitCode, -1);
  h.st.finished = true;
  r.step(h, 0.1);
  EXPECT_EQ(h.exitCode, 0);
}

TEST(Script, WaitSettingWaitsForTheSessionToRenderIt) {
  ScriptRunner r(parseScript("wait-setting direct light; quit"));
  FakeHost h;
  r.step(h, 0.0);
  EXPECT_EQ(h.exitCode, -1);
  h.direct = "light";
  r.step(h, 0.1);
  EXPECT_EQ(h.exitCode, 0);
}

TEST(Script, WaitFramesCountsFromTheCommandsStart) {
  ScriptRunner r(parseScript("wait-frames 3; quit"));
  FakeHost h;
  h.frames = 10;
  r.step(h, 0.0);
  h.frames = 12;
  r.step(h, 0.1);
  EXPECT_EQ(h.exitCode, -1);
  h.frames = 13;
  r.step(h, 0.2);
  EXPECT_EQ(h.exitCode, 0);
}

TEST(Script, AFailingCommandEndsTheScriptWithCode3) {
  ScriptRunner r(parseScript("set bogus 1; quit"));
  FakeHost h;
  r.step(h, 0.0);
  EXPECT_EQ(h.exitCode, 3);
  ASSERT_EQ(h.logs.size(), 1u);
  EXPECT_NE(h.logs[0].find("unknown setting 'bogus'"), std::string::npos);
  EXPECT_TRUE(r.done());
}

TEST(Script, WaitsTimeOut) {
  ScriptRunner r(parseScript("timeout 2; wait-spp 4; quit"));
  FakeHost h;
  r.step(h, 0.0);
  r.step(h, 1.9);
  EXPECT_EQ(h.exitCode, -1);
  r.step(h, 2.1);
  EXPECT_EQ(h.exitCode, 3);
  ASSERT_FALSE(h.logs.empty());
  EXPECT_NE(h.logs[0].find("timeout"), std::string::npos);
}

}  // namespace
}  // namespace paprsek::viewer
