#include "viewer/script.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "viewer/presets/presets.h"

namespace paprsek::viewer {
namespace {

struct Signature {
  const char* name;
  int args;     ///< -1: one or more words, joined (paths may hold spaces)
  int numbers;  ///< how many leading arguments must be numbers
  const char* usage;
};

constexpr Signature kCommands[] = {
    {"wait-spp", 1, 1, "N"},       {"wait-epoch", 1, 1, "N"},   {"wait-setting", 2, 0, "KEY VALUE"},
    {"wait-preview", 0, 0, ""},    {"wait-frames", 1, 1, "N"},  {"wait-snapshots", 0, 0, ""},
    {"sleep", 1, 1, "SECONDS"},    {"orbit", 2, 2, "DX DY"},    {"pan", 2, 2, "DX DY"},
    {"dolly", 1, 1, "STEPS"},      {"key", 1, 0, "CHORD"},      {"set", 2, 0, "KEY VALUE"},
    {"view", 1, 0, "NAME"},        {"exposure", 1, 1, "STOPS"}, {"ref", -1, 0, "FILE.exr"},
    {"open", -1, 0, "SCENE"}, {"snapshot", 0, 0, ""},      {"screenshot", -1, 0, "FILE.png"},
    {"timeout", 1, 1, "SECONDS"},  {"quit", 0, 0, ""},          {"wait-paused", 0, 0, ""},
    {"ab", 1, 0, "on|off"},        {"ab-set", 2, 0, "KEY VALUE"}, {"ab-split", 1, 1, "X"},
    {"wait-ab-spp", 1, 1, "N"},    {"wait-ab-setting", 2, 0, "KEY VALUE"},
    {"preset", 1, 0, "NAME"},      {"wait-reference", 0, 0, ""},
};

bool isNumber(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(v);
}

double num(const ScriptCommand& c, size_t i) { return std::strtod(c.args[i].c_str(), nullptr); }

std::string describe(const ScriptCommand& c) {
  std::string s = c.name;
  for (const std::string& a : c.args) s += " " + a;
  return "script command " + std::to_string(c.index) + " '" + s + "'";
}

}  // namespace

std::vector<ScriptCommand> parseScript(std::string_view text) {
  std::vector<ScriptCommand> out;
  std::string current;
  auto flush = [&] {
    std::istringstream in(current);
    ScriptCommand c;
    std::string word;
    if (!(in >> c.name)) return;
    while (in >> word) c.args.push_back(word);
    c.index = int(out.size()) + 1;
    const Signature* sig = nullptr;
    for (const Signature& s : kCommands)
      if (c.name == s.name) sig = &s;
    if (!sig) {
      std::string names;
      for (const Signature& s : kCommands) (names += names.empty() ? "" : ", ") += s.name;
      throw ScriptError(describe(c) + ": unknown command (known: " + names + ")");
    }
    if (sig->args < 0) {
      if (c.args.empty()) throw ScriptError(describe(c) + ": " + c.name + " needs " + sig->usage);
      std::string joined;
      for (const std::string& a : c.args) (joined += joined.empty() ? "" : " ") += a;
      c.args = {joined};
    } else if (int(c.args.size()) != sig->args) {
      throw ScriptError(describe(c) + ": " + c.name + " needs " + std::to_string(sig->args) +
                        " argument" + (sig->args == 1 ? "" : "s") +
                        (sig->args ? std::string(" (") + sig->usage + ")" : std::string()));
    }
    for (int i = 0; i < sig->numbers; ++i)
      if (!isNumber(c.args[i]))
        throw ScriptError(describe(c) + ": '" + c.args[i] + "' is not a number");
    if (c.name == "ab" && c.args[0] != "on" && c.args[0] != "off")
      throw ScriptError(describe(c) + ": ab takes on or off, not '" + c.args[0] + "'");
    if (c.name == "ab-split" && !(num(c, 0) >= 0 && num(c, 0) <= 1))
      throw ScriptError(describe(c) + ": the divider position " + c.args[0] +
                        " is not a fraction of the image width in [0, 1]");
    if (c.name == "preset" && !findPreset(c.args[0]))
      throw ScriptError(describe(c) + ": unknown preset '" + c.args[0] +
                        "' (presets: " + presetNames() + ")");
    if (c.name == "key" && !parseChord(c.args[0]))
      throw ScriptError(describe(c) + ": '" + c.args[0] +
                        "' is not a key (e.g. 2, shift+e, space)");
    out.push_back(std::move(c));
  };
  bool comment = false;
  for (char ch : text) {
    if (ch == '\n') {
      comment = false;
      flush();
      current.clear();
    } else if (comment) {
      continue;
    } else if (ch == '#') {
      comment = true;
    } else if (ch == ';') {
      flush();
      current.clear();
    } else {
      current += ch;
    }
  }
  flush();
  return out;
}

void ScriptRunner::step(ScriptHost& host, double now) {
  while (next_ < commands_.size()) {
    const ScriptCommand& c = commands_[next_];
    if (!started_) {
      started_ = true;
      startTime_ = now;
      startFrame_ = host.framesDrawn();
    }
    if (!run(c, host, now)) {
      if (now - startTime_ > timeout_) {
        host.log("script-error command=" + std::to_string(c.index) + " what=timeout");
        host.quit(3);
        next_ = commands_.size();
      }
      return;
    }
    started_ = acted_ = false;
    ++next_;
  }
}

bool ScriptRunner::run(const ScriptCommand& c, ScriptHost& host, double now) {
  auto fail = [&](const std::string& problem) {
    host.log("script-error command=" + std::to_string(c.index) + " what=\"" + problem + "\"");
    host.quit(3);
    next_ = commands_.size();
    return false;
  };
  const std::string& n = c.name;
  if (n == "wait-spp") {
    if (host.busy()) return false;
    const SessionStats st = host.stats();
    const int want = int(num(c, 0));
    const int shown = host.shownSpp();
    return shown >= 0 && (shown >= want || (st.finished && shown >= st.spp));
  }
  if (n == "wait-epoch") return !host.busy() && host.stats().epoch >= uint64_t(num(c, 0));
  if (n == "wait-setting") return !host.busy() && host.renderedSetting(c.args[0]) == c.args[1];
  if (n == "wait-preview") return !host.busy() && host.showsCurrentEpoch();
  if (n == "wait-frames") {
    if (host.framesDrawn() >= startFrame_ + uint64_t(num(c, 0))) return true;
    host.requestFrame();
    return false;
  }
  if (n == "wait-snapshots") return host.pendingSnapshots() == 0;
  if (n == "wait-paused") return !host.busy() && host.stats().paused;
  if (n == "wait-reference") return !host.busy() && host.referenceLoaded();
  if (n == "wait-ab-spp" || n == "wait-ab-setting") {
    if (host.busy()) return false;  // a scene (or a preset's) is loading
    if (!host.abOn()) return fail(n + ": A/B is off (ab on first)");
    if (n == "wait-ab-setting") return host.abRenderedSetting(c.args[0]) == c.args[1];
    const int want = int(num(c, 0));
    for (AbSide side : {AbSide::A, AbSide::B}) {
      const SessionStats st = host.abStats(side);
      const int shown = host.abShownSpp(side);
      if (!(shown >= 0 && (shown >= want || (st.finished && shown >= st.spp)))) return false;
    }
    return true;
  }
  if (n == "sleep") return now - startTime_ >= num(c, 0);
  if (n == "orbit")
    host.orbit(float(num(c, 0)), float(num(c, 1)));
  else if (n == "pan")
    host.pan(float(num(c, 0)), float(num(c, 1)));
  else if (n == "dolly")
    host.dolly(float(num(c, 0)));
  else if (n == "key")
    host.press(*parseChord(c.args[0]));
  else if (n == "set") {
    if (const std::string e = host.set(c.args[0], c.args[1]); !e.empty()) return fail(e);
  } else if (n == "view") {
    if (const std::string e = host.view(c.args[0]); !e.empty()) return fail(e);
  } else if (n == "exposure")
    host.exposure(float(num(c, 0)));
  else if (n == "ref") {
    if (const std::string e = host.loadReference(c.args[0]); !e.empty()) return fail(e);
  } else if (n == "open") {
    if (const std::string e = host.open(c.args[0]); !e.empty()) return fail(e);
  } else if (n == "ab") {
    if (const std::string e = host.ab(c.args[0] == "on"); !e.empty()) return fail("ab: " + e);
  } else if (n == "ab-set") {
    if (const std::string e = host.abSet(c.args[0], c.args[1]); !e.empty())
      return fail("ab-set: " + e);
  } else if (n == "ab-split") {
    if (const std::string e = host.abSplit(num(c, 0)); !e.empty()) return fail("ab-split: " + e);
  } else if (n == "preset") {
    if (const std::string e = host.preset(c.args[0]); !e.empty()) return fail("preset: " + e);
  } else if (n == "snapshot")
    host.snapshot();
  else if (n == "screenshot") {
    if (!acted_) host.screenshot(c.args[0]);
    acted_ = true;
    return host.pendingScreenshots() == 0;
  } else if (n == "timeout")
    timeout_ = num(c, 0);
  else if (n == "quit") {
    host.quit(0);
  }
  return true;
}

}  // namespace paprsek::viewer
