// User text reaches emitted code only through emit_user_text (isd/codegen/user_text.h): the regression
// of a file name that ended the banner comment and had its rest compiled and run, and seeded random
// hostile names, file names and expressions checked with emitted_text_check.h (the fuzz target
// fuzz/fuzz_codegen.cpp runs the same check on libFuzzer's inputs).
#include "emitted_text_check.h"
#include "isd/codegen/emit.h"
#include "isd/codegen/emit_network.h"
#include "isd/codegen/loader.h"
#include "isd/codegen/user_text.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace isd::codegen;
using isd::codegen::test::emitted_text_violation;

namespace {

/// The C++ meaning of a literal that emit_user_text(…, StringLiteral) made: quotes off, \ooo decoded.
std::string decode_literal(const std::string& lit) {
  std::string out;
  for (size_t i = 1; i + 1 < lit.size(); ++i) {
    if (lit[i] == '\\') {
      out += static_cast<char>((lit[i + 1] - '0') * 64 + (lit[i + 2] - '0') * 8 + (lit[i + 3] - '0'));
      i += 3;
    } else {
      out += lit[i];
    }
  }
  return out;
}

/// A temporary directory, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "isd-user-text-XXXXXX").string();
    if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp");
    path = t;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

const char* const kProbeNetwork = R"(network user_text_probe
param m = 300
param k = 20000 [0, 30000]
param c = 1000
mass body top m
spring s top road F = k*x
damper d top road c = c
road road
output SWS = disp(top)
)";

/// Random bytes, biased to those with a meaning in C++ source and in file names.
std::string hostile(std::mt19937_64& rng, size_t max_len) {
  static const std::string nasty = "\n\r\t\\\"'?*/#%<>(){};= \x01\x7f\xc3\xa9\xff";
  std::uniform_int_distribution<size_t> len(0, max_len);
  std::uniform_int_distribution<int> kind(0, 3), byte(0, 255);
  std::string s;
  for (size_t n = len(rng), i = 0; i < n; ++i) {
    switch (kind(rng)) {
      case 0:
        s += static_cast<char>(byte(rng));
        break;
      case 1:
        s += static_cast<char>('a' + byte(rng) % 26);
        break;
      default:
        s += nasty[static_cast<size_t>(byte(rng)) % nasty.size()];
        break;
    }
  }
  if (std::uniform_int_distribution<int>(0, 7)(rng) == 0)
    s += "\nint pwned = std::system(\"touch PWNED\"); /* */ \?\?/";
  return s;
}

}  // namespace

TEST(EmitUserText, IdentifiersPassAndAnythingElseIsRefused) {
  EXPECT_EQ(emit_user_text("series_isd", UserText::Identifier), "series_isd");
  EXPECT_EQ(emit_user_text("_x9", UserText::Identifier), "_x9");
  for (const char* bad : {"", "9lives", "a b", "a\nb", "a-b", "a;system", "\xc3\xa9t\xc3\xa9"})
    EXPECT_THROW(emit_user_text(bad, UserText::Identifier), std::invalid_argument) << bad;
}

TEST(EmitUserText, CommentsKeepTheWhitelistAndPercentEncodeTheRest) {
  EXPECT_EQ(emit_user_text("passive_2.isd", UserText::Comment), "passive_2.isd");
  EXPECT_EQ(emit_user_text("a/b,c+d-e", UserText::Comment), "a/b,c+d-e");
  EXPECT_EQ(emit_user_text("x\nint y;", UserText::Comment), "x%0Aint%20y%3B");
  EXPECT_EQ(emit_user_text("*/ \?\?/ \\ %", UserText::Comment), "%2A/%20%3F%3F/%20%5C%20%25");
  EXPECT_EQ(emit_user_text("\xc3\xa9", UserText::Comment), "%C3%A9");
}

TEST(EmitUserText, StringLiteralsEscapeEverythingButPlainPrintableAsciiAndMeanTheText) {
  EXPECT_EQ(emit_user_text("BA", UserText::StringLiteral), "\"BA\"");
  EXPECT_EQ(emit_user_text("det = b*m1 (x/y)", UserText::StringLiteral), "\"det = b*m1 (x/y)\"");
  EXPECT_EQ(emit_user_text("a\"b\\c\?\?=\n", UserText::StringLiteral), "\"a\\042b\\134c\\077\\077=\\012\"");
  std::mt19937_64 rng(20261217);
  for (int i = 0; i < 500; ++i) {
    const std::string s = hostile(rng, 30);
    const std::string lit = emit_user_text(s, UserText::StringLiteral);
    EXPECT_EQ(isd::codegen::test::literal_violation(lit), "");
    EXPECT_EQ(decode_literal(lit), s);
  }
}

// The bug (#12): the network file's name was copied unescaped into the banner comment; a newline in
// it ended the comment and the rest was compiled into the model and run when it was loaded.
TEST(UserText, NetworkFileNameWithNewlineAndSystemCallIsNotCompiledOrRun) {
  TempDir tmp;
  const std::string injected = "int pwned = std::system(\"touch PWNED\");";
  // No '/' in it (a file name cannot hold one); the last line soaks up the banner's " — do not edit.".
  const fs::path file = tmp.path / ("evil\n#include <cstdlib>\n" + injected + "\n#define ISD_PWNED_TAIL");
  std::ofstream(file) << kProbeNetwork;

  const EmittedCode code = emit_network_file(file.string(), EmitOptions{true});
  for (const std::string* text : {&code.header, &code.source}) {
    std::istringstream lines(*text);
    for (std::string line; std::getline(lines, line);) {
      EXPECT_NE(line, injected);
      EXPECT_EQ(line.find("system("), std::string::npos) << line;
      EXPECT_NE(line, "#include <cstdlib>");
    }
  }
  const EmittedCode benign = emit_network_text(kProbeNetwork, "benign.isd", EmitOptions{true});
  EXPECT_EQ(emitted_text_violation(code.source, benign.source), "");
  EXPECT_EQ(emitted_text_violation(code.header, benign.header), "");

  // The run-time path: compile, load (constructors run at dlopen) and use the model, in tmp.
  const fs::path cwd = fs::current_path();
  fs::current_path(tmp.path);
  LoadOptions lo;
  lo.no_builtin = true;
  lo.cache_dir = (tmp.path / "cache").string();
  std::string error;
  try {
    const LoadedNetwork net = load_network(file.string(), lo);
    std::vector<double> cache(static_cast<size_t>(net.model->n_cache) + 1);
    EXPECT_EQ(net.model->prepare(net.model->param_default, cache.data()), 0);
  } catch (const std::exception& e) {
    error = e.what();
  }
  fs::current_path(cwd);
  EXPECT_EQ(error, "");
  EXPECT_FALSE(fs::exists(tmp.path / "PWNED")) << "the file name's code ran";
}

TEST(UserText, HostileNamesAndFileNamesChangeOnlyLiteralsAndComments) {
  // Seeded: 3000 models whose state, parameter and output names, reasons and file name are random
  // bytes, each against the same model with benign names.
  std::mt19937_64 rng(12);
  std::vector<std::string> plain;
  for (int i = 0; i < 16; ++i) plain.push_back("n" + std::to_string(i));
  const isd::synth::DerivedModel benign_dm = isd::codegen::test::tiny_model(plain, "dir/benign.isd");
  const EmittedCode benign = emit_model(benign_dm);
  int refused = 0;
  for (int it = 0; it < 3000; ++it) {
    std::vector<std::string> names;
    for (int i = 0; i < 16; ++i) names.push_back(hostile(rng, 24));
    isd::synth::DerivedModel dm = isd::codegen::test::tiny_model(names, hostile(rng, 40) + "/" + hostile(rng, 40));
    if (it % 10 == 0) {  // a hostile network name is refused, never emitted
      dm.name = hostile(rng, 12);
      bool ok = true;
      try {
        (void)emit_user_text(dm.name, UserText::Identifier);
      } catch (const std::invalid_argument&) {
        ok = false;
      }
      if (!ok) {
        EXPECT_THROW(emit_model(dm), std::invalid_argument) << it;
        ++refused;
        continue;
      }
      dm.name = benign_dm.name;
    }
    const EmittedCode code = emit_model(dm);
    ASSERT_EQ(emitted_text_violation(code.source, benign.source), "") << "input " << it;
    ASSERT_EQ(emitted_text_violation(code.header, benign.header), "") << "input " << it;
  }
  EXPECT_GT(refused, 250);
}

TEST(UserText, RandomExpressionsUnderHostileFileNamesEmitOnlyTheBenignTokens) {
  // Seeded random force laws in a parsed network: whatever the law, the file name changes nothing
  // but the banner, and what is emitted lexes.
  std::mt19937_64 rng(7);
  const std::vector<std::string> atoms = {"k", "c", "m", "x", "2", "0.5", "1e-3", "k*x", "(x - 1)"};
  const std::vector<std::string> ops = {" + ", " - ", "*", "/", "^"};
  const std::vector<std::string> fns = {"tanh", "exp", "sqrt", "sin", "atan", "abs"};
  auto pick = [&](const std::vector<std::string>& v) {
    return v[std::uniform_int_distribution<size_t>(0, v.size() - 1)(rng)];
  };
  std::function<std::string(int)> expr = [&](int depth) -> std::string {
    const int r = std::uniform_int_distribution<int>(0, depth > 0 ? 3 : 0)(rng);
    if (r == 0) return pick(atoms);
    if (r == 1) return pick(fns) + "(" + expr(depth - 1) + ")";
    return "(" + expr(depth - 1) + pick(ops) + expr(depth - 1) + ")";
  };
  int emitted = 0;
  for (int it = 0; it < 60; ++it) {
    std::string text = kProbeNetwork;
    const std::string law = "k*x + " + expr(3);
    text.replace(text.find("F = k*x"), 7, "F = " + law);
    EmittedCode code, benign;
    isd::synth::DerivedModel dm;
    try {
      benign = emit_network_text(text, "benign.isd", {}, nullptr, &dm);
    } catch (const std::exception&) {
      continue;  // not a law the reader or the derivation takes: nothing is emitted
    }
    // The same derivation under a hostile file name (two parses of one text can give the emitter
    // differently ordered expressions for some laws, so the comparison holds the derivation fixed).
    dm.file = hostile(rng, 40) + "/" + hostile(rng, 40);
    code = emit_model(dm);
    ++emitted;
    ASSERT_EQ(emitted_text_violation(code.source, benign.source), "") << law;
    ASSERT_EQ(emitted_text_violation(code.header, benign.header), "") << law;
  }
  EXPECT_GT(emitted, 20);
}
