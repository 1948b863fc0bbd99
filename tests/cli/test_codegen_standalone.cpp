// `isd codegen NET -o DIR` writes everything a user needs to build the emitted code outside the
// project: the test builds DIR with its own CMakeLists.txt in a clean directory (no include path
// into this source tree), links a small program against the library and checks the model's table;
// and the banner of the emitted files names a command that exists.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(CodegenStandalone, OutputDirectoryBuildsOnItsOwnAndTheBannerNamesARealCommand) {
  const fs::path dir = fs::temp_directory_path() / ("isd-codegen-standalone-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "model";
  ASSERT_EQ(run("'" ISD_BINARY "' codegen series_isd -o '" + out.string() + "' 2> '" + (dir / "err").string() + "'"), 0)
      << slurp(dir / "err");
  for (const char* f : {"series_isd.h", "series_isd.cpp", "isd/model.h", "CMakeLists.txt"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  const std::string err = slurp(dir / "err");
  EXPECT_NE(err.find("cmake -S"), std::string::npos) << err;
  EXPECT_NE(err.find("-shared"), std::string::npos) << err;

  // The banner's regeneration command is a real subcommand of the installed program.
  const std::string src = slurp(out / "series_isd.cpp");
  EXPECT_NE(src.find("isd codegen"), std::string::npos) << src.substr(0, 300);

  // A user's project: the emitted directory as a subdirectory, and a program using the table.
  std::ofstream(dir / "CMakeLists.txt") << "cmake_minimum_required(VERSION 3.16)\nproject(user LANGUAGES CXX)\n"
                                           "add_subdirectory(model)\nadd_executable(user main.cpp)\n"
                                           "target_link_libraries(user PRIVATE isd_model_series_isd)\n";
  std::ofstream(dir / "main.cpp")
      << "#include \"series_isd.h\"\n#include <cstdio>\n"
         "int main() { const isd_model* m = isd_model_series_isd();\n"
         "  std::printf(\"%s %d %d %d\\n\", m->name, m->n_states, m->n_params, m->n_outputs);\n"
         "  return (m->n_states == ISD_SERIES_ISD_N_STATES && m->abi_version == ISD_MODEL_ABI_VERSION) ? 0 : 1; }\n";
  const std::string log = (dir / "build.log").string();
  ASSERT_EQ(run("cmake -S '" + dir.string() + "' -B '" + (dir / "build").string() + "' > '" + log +
                "' 2>&1 && cmake --build '" + (dir / "build").string() + "' >> '" + log + "' 2>&1"),
            0)
      << slurp(log);
  ASSERT_EQ(run("'" + (dir / "build" / "user").string() + "' > '" + (dir / "user.out").string() + "'"), 0);
  EXPECT_EQ(slurp(dir / "user.out").rfind("series_isd 5 ", 0), 0u) << slurp(dir / "user.out");
  fs::remove_all(dir);
}

}  // namespace
