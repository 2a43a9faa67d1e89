// The reading rules of spec/CLI.md ("Reading input", "--set"), one test per class, through the
// reader the command line uses (scenario_input.hpp); special files and the step limit also
// through the tool itself; the fuzz harness's outcome lines.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>

#include <sys/stat.h>

#include "cli_process.hpp"
#include "common.hpp"
#include "scenario_input.hpp"

namespace fs = std::filesystem;
using flexarm::ValidationError;
using flexarm::cli::FileKind;
using flexarm::test::run_cli;
using flexarm::test::lines_of;
using flexarm::test::TempDir;
using flexarm::test::write_file;
using nlohmann::json;

namespace {

/// The error (key, rule) reading `text` as a scenario of `kind` gives; ("", "") when it is valid.
std::pair<std::string, std::string> error_of(const std::string& text, FileKind kind = FileKind::json) {
    try {
        flexarm::cli::scenario_from(flexarm::cli::parse_document(text, kind, "FILE"));
        return {"", ""};
    } catch (const ValidationError& e) {
        return {e.key(), e.rule()};
    }
}

/// The error of the benchmark with these --set assignments.
std::pair<std::string, std::string> set_error(const std::vector<std::string>& sets) {
    try {
        json doc = json::object();
        for (const auto& s : sets) flexarm::cli::apply_set(doc, s);
        flexarm::cli::scenario_from(doc);
        return {"", ""};
    } catch (const ValidationError& e) {
        return {e.key(), e.rule()};
    }
}

flexarm::Scenario with_sets(const std::string& base_toml, const std::vector<std::string>& sets) {
    json doc = flexarm::cli::parse_toml(base_toml, "base");
    for (const auto& s : sets) flexarm::cli::apply_set(doc, s);
    return flexarm::cli::scenario_from(doc);
}

bool starts(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

TEST(CliInput, FileKindIsTheExtensionInAnyCase) {
    EXPECT_EQ(flexarm::cli::file_kind("a/s.json"), FileKind::json);
    EXPECT_EQ(flexarm::cli::file_kind("S.JSON"), FileKind::json);
    EXPECT_EQ(flexarm::cli::file_kind("s.Toml"), FileKind::toml);
    EXPECT_EQ(flexarm::cli::file_kind("S.TOML"), FileKind::toml);
    EXPECT_FALSE(flexarm::cli::file_kind("s.yaml"));
    EXPECT_FALSE(flexarm::cli::file_kind("dir.json/s"));
    EXPECT_FALSE(flexarm::cli::file_kind("json"));
    TempDir t("kind");
    write_file(t / "S.TOML", "[plant]\nstiffness = 30\n");
    EXPECT_EQ(flexarm::cli::read_scenario_file((t / "S.TOML").string(), "S.TOML")["plant"]["stiffness"], 30);
    write_file(t / "s.yaml", "{}");
    try {
        flexarm::cli::read_scenario_file((t / "s.yaml").string(), "s.yaml");
        FAIL();
    } catch (const ValidationError& e) {
        EXPECT_EQ(e.key(), "s.yaml");
    }
}

TEST(CliInput, SpecialFilesExitTwoQuickly) {
    TempDir t("special");
    ASSERT_EQ(::mkfifo((t / "fifo.json").c_str(), 0600), 0);
    for (const std::string& path : {std::string("/dev/zero"), t.path().string(), (t / "fifo.json").string()}) {
        const auto start = std::chrono::steady_clock::now();
        const auto o = run_cli({"run", path, "--out", (t / "o").string()}, {}, 20);
        const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        EXPECT_FALSE(o.timed_out) << path;
        EXPECT_EQ(o.status, 2) << path;
        EXPECT_LT(took, 5.0) << path;
        EXPECT_TRUE(starts(o.err, "flexarm-cpp: " + path + ": ")) << o.err;
        EXPECT_FALSE(fs::exists(t / "o"));
    }
}

TEST(CliInput, FilesOverOneMiBAreRefused) {
    TempDir t("size");
    write_file(t / "big.json", "{" + std::string(flexarm::cli::kMaxFileBytes, ' ') + "}");
    try {
        flexarm::cli::read_scenario_file((t / "big.json").string(), "big.json");
        FAIL();
    } catch (const ValidationError& e) {
        EXPECT_EQ(e.key(), "big.json");
        EXPECT_NE(e.rule().find("larger than 1 MiB"), std::string::npos);
    }
    write_file(t / "max.json", "{" + std::string(flexarm::cli::kMaxFileBytes - 2, ' ') + "}");  // exactly 1 MiB
    EXPECT_TRUE(flexarm::cli::read_scenario_file((t / "max.json").string(), "max.json").is_object());
}

TEST(CliInput, SyntaxErrorsAndTrailingContentNameTheFile) {
    for (const std::string text : {"{\"plant\": {\"stiffness\": 30}} xyz", "{} {}", "{\"plant\": ", "{\"plant\": {\"stiffness\": NaN}}", "", "[1, 2]", "3"}) {
        const auto [key, rule] = error_of(text);
        EXPECT_EQ(key, "FILE") << text;
    }
    EXPECT_EQ(error_of("[plant\nstiffness = 1\n", FileKind::toml).first, "FILE");
}

TEST(CliInput, NestingDeeperThanTheSchemaIsATypeErrorAndBeyond64TheFileIsRefused) {
    auto nested = [](int n) { return std::string(n, '[') + "1" + std::string(n, ']'); };
    // 2 (root, plant) + 62 arrays = 64 levels: parsed, a type error of the key
    auto e = error_of("{\"plant\": {\"stiffness\": " + nested(62) + "}}");
    EXPECT_EQ(e.first, "plant.stiffness");
    EXPECT_TRUE(starts(e.second, "must be a number")) << e.second;
    e = error_of("{\"initial\": {\"state\": [[0], 0, 0, 0]}}");
    EXPECT_EQ(e.first, "initial.state");
    EXPECT_TRUE(starts(e.second, "must be a list of numbers")) << e.second;
    e = error_of("{\"plant\": {\"stiffness\": " + nested(63) + "}}");
    EXPECT_EQ(e, std::make_pair(std::string("FILE"), std::string("nested deeper than 64 levels")));
    e = error_of("{\"plant\": {\"stiffness\": " + nested(100000) + "}}");
    EXPECT_EQ(e.first, "FILE");
    // TOML: arrays, inline tables, dotted keys and table headers
    e = error_of("[plant]\nstiffness = " + nested(62) + "\n", FileKind::toml);
    EXPECT_EQ(e.first, "plant.stiffness");
    EXPECT_EQ(error_of("[plant]\nstiffness = " + nested(63) + "\n", FileKind::toml).first, "FILE");
    std::string dotted = "a";
    for (int i = 0; i < 200000; ++i) dotted += ".a";
    EXPECT_EQ(error_of(dotted + " = 1\n", FileKind::toml), std::make_pair(std::string("FILE"), std::string("nested deeper than 64 levels")));
    EXPECT_EQ(error_of("[" + dotted + "]\n", FileKind::toml).first, "FILE");
    std::string inl;
    for (int i = 0; i < 100; ++i) inl += "{a=";
    EXPECT_EQ(error_of("x = " + inl + "1" + std::string(100, '}') + "\n", FileKind::toml).first, "FILE");
    // numbers and strings with dots or brackets do not count
    EXPECT_EQ(error_of("description = \"" + std::string(200, '[') + dotted.substr(0, 400) + "\"\n[plant]\nstiffness = 40.5\n", FileKind::toml).first, "");
}

TEST(CliInput, DuplicateKeysAreErrorsOfTheKey) {
    EXPECT_EQ(error_of("{\"plant\": {\"stiffness\": 30, \"stiffness\": 20}}"), std::make_pair(std::string("plant.stiffness"), std::string("duplicate key")));
    EXPECT_EQ(error_of("{\"name\": \"a\", \"name\": \"b\"}").first, "name");
    EXPECT_EQ(error_of("{\"plant\": {}, \"plant\": {}}").first, "plant");
    EXPECT_EQ(error_of("[plant]\nstiffness = 30\nstiffness = 20\n", FileKind::toml), std::make_pair(std::string("plant.stiffness"), std::string("duplicate key")));
    EXPECT_EQ(error_of("[plant]\nstiffness = 30\n[plant]\nlink_inertia = 1\n", FileKind::toml).first, "plant");
    EXPECT_EQ(error_of("plant.stiffness = 30\nplant.stiffness = 20\n", FileKind::toml).first, "plant.stiffness");
    // a quoted key is named as TOML reads it: quotes, dots and brackets inside it are part of the name,
    // escapes are decoded (a fuzzed table name with an apostrophe lost it before)
    EXPECT_EQ(error_of("[\"a')b\"]\nx = 1\n[\"a')b\"]\n", FileKind::toml).first, "a')b");
    EXPECT_EQ(error_of("[ plant ]\n\"stiff.ness\" = 1\n\"stiff.ness\" = 2\n", FileKind::toml).first, "plant.stiff.ness");
    EXPECT_EQ(error_of("[plant]\n'a\"b' = 1\n'a\"b' = 2\n", FileKind::toml).first, "plant.a\"b");
    EXPECT_EQ(error_of("[x . \"y]z\"]\nq = 1\n[x.\"y]z\"]\n", FileKind::toml).first, "x.y]z");
    EXPECT_EQ(error_of("[\"\\u00e9\\t\"]\nq = 1\n[\"\\u00e9\\t\"]\n", FileKind::toml).first, "\u00e9\t");
}

TEST(CliInput, NumbersAcceptIntegersNotBooleansStringsOrOneElementLists) {
    EXPECT_EQ(error_of("{\"plant\": {\"stiffness\": 30}}").first, "");
    EXPECT_EQ(error_of("[plant]\nstiffness = 30\n", FileKind::toml).first, "");
    for (const std::string v : {"true", "\"30\"", "[30]", "{}", "null"}) {
        const auto e = error_of("{\"plant\": {\"stiffness\": " + v + "}}");
        EXPECT_EQ(e.first, "plant.stiffness") << v;
        EXPECT_TRUE(starts(e.second, "must be a number")) << e.second;
    }
    const auto e = error_of("[plant]\nstiffness = 1979-05-27\n", FileKind::toml);
    EXPECT_EQ(e, std::make_pair(std::string("plant.stiffness"), std::string("must be a number (got 1979-05-27)")));
    EXPECT_EQ(error_of("name = 1979-05-27\n", FileKind::toml).first, "name");  // a date is not text either
}

TEST(CliInput, OverflowIsNotAFiniteNumber) {
    const std::pair<std::string, std::string> want{"plant.stiffness", "must be a finite number (got 1e400)"};
    EXPECT_EQ(error_of("{\"plant\": {\"stiffness\": 1e400}}"), want);
    EXPECT_EQ(error_of("[plant]\nstiffness = 1e400\n", FileKind::toml), want);
    EXPECT_EQ(set_error({"plant.stiffness=1e400"}), want);
    EXPECT_EQ(error_of("{\"plant\": {\"stiffness\": -1e400}}").second, "must be a finite number (got -1e400)");
    EXPECT_EQ(error_of("{\"reference\": {\"amplitudes\": [1e400, 1]}}").first, "reference.amplitudes");
}

TEST(CliInput, IntegersAboveTwoToThe53AreRefused) {
    const std::string rule = "must be an integer of magnitude at most 2^53";
    for (const std::string v : {"9007199254740993", "-9007199254740993", "100000000000000000000", "-100000000000000000000"}) {
        auto e = error_of("{\"sensing\": {\"seed\": " + v + "}}");
        EXPECT_EQ(e.first, "sensing.seed") << v;
        EXPECT_TRUE(starts(e.second, rule)) << v << ": " << e.second;
        e = error_of("[sensing]\nseed = " + v + "\n", FileKind::toml);
        EXPECT_EQ(e.first, "sensing.seed") << v;
        EXPECT_TRUE(starts(e.second, rule)) << v << ": " << e.second;
        e = set_error({"sensing.seed=" + v});
        EXPECT_EQ(e.first, "sensing.seed") << v;
        EXPECT_TRUE(starts(e.second, rule)) << v << ": " << e.second;
        e = error_of("{\"plant\": {\"stiffness\": " + v + "}}");  // a number key too
        EXPECT_TRUE(starts(e.second, rule)) << v << ": " << e.second;
    }
    EXPECT_EQ(error_of("{\"sensing\": {\"seed\": 9007199254740992}}").first, "");
    EXPECT_EQ(error_of("[sensing]\nseed = 9007199254740992\n", FileKind::toml).first, "");
    EXPECT_EQ(error_of("{\"plant\": {\"stiffness\": 1e20}, \"sim\": {\"dt\": 1e-12, \"t_final\": 1e-11}}").first, "");  // a float literal is fine
}

TEST(CliInput, KeysMatchExactlyButSetIgnoresSpacesAroundKeyAndValue) {
    EXPECT_EQ(error_of("{\"plant\": {\" stiffness\": 30}}"), std::make_pair(std::string("plant. stiffness"), std::string("unknown key")));
    EXPECT_EQ(error_of("{\"plant \": {}}").first, "plant ");
    EXPECT_EQ(error_of("{\"plant.stiffness\": 30}").first, "plant.stiffness");  // a dotted JSON key is no path
    const auto sc = with_sets("", {"  plant.stiffness  =  30 ", " name = my_run"});
    EXPECT_EQ(sc.plant.stiffness, 30.0);
    EXPECT_EQ(sc.name, "my_run");
}

TEST(CliInput, TheStepLimitIsRefusedBeforeAllocatingWithTheSize) {
    const auto e = set_error({"sim.t_final=6000"});
    EXPECT_EQ(e.first, "sim.t_final");
    EXPECT_NE(e.second.find("MB"), std::string::npos) << e.second;
    EXPECT_EQ(set_error({"sim.t_final=1e9"}).first, "sim.t_final");
    TempDir t("limit");
    const auto start = std::chrono::steady_clock::now();
    const auto o = run_cli({"run", "--set", "sim.t_final=15000", "--out", (t / "o").string()});
    EXPECT_EQ(o.status, 2);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
    EXPECT_TRUE(starts(o.err, "flexarm-cpp: sim.t_final: ")) << o.err;
    EXPECT_FALSE(fs::exists(t / "o"));
}

TEST(CliInput, SetValuesAreTomlValuesElseBareStrings) {
    auto sc = with_sets("", {"plant.stiffness=10", "adaptation.J_bounds=[0.05, 3]", "description=\"two words\"", "name=my_run",
                             "controller.stiffness=\"plant\"", "sensing.seed=7"});
    EXPECT_EQ(sc.plant.stiffness, 10.0);
    EXPECT_EQ(sc.adaptation.J_max, 3.0);
    EXPECT_EQ(sc.description, "two words");
    EXPECT_EQ(sc.name, "my_run");
    EXPECT_EQ(sc.sensing.seed, 7);
    EXPECT_EQ(set_error({"plant.stiffness=10 abc"}), std::make_pair(std::string("plant.stiffness"), std::string("must be a number (got '10 abc')")));
    EXPECT_EQ(set_error({"plant.stiffness=true"}).first, "plant.stiffness");
    EXPECT_EQ(set_error({"plant.stiffness=[10]"}).first, "plant.stiffness");
    EXPECT_EQ(set_error({"plant.stiffness=nan"}).second, "must be a finite number (got nan)");
    // the last of a key given twice wins
    EXPECT_EQ(with_sets("", {"plant.stiffness=10", "plant.stiffness=20"}).plant.stiffness, 20.0);
    // a value cannot smuggle in another key
    EXPECT_EQ(set_error({"name=a\nplant.stiffness = -1"}).first, "name");
}

TEST(CliInput, SetOneKeyNeverAWholeSection) {
    const std::string base = "[plant]\nlink_inertia = 0.5\nstiffness = 30\n";
    EXPECT_EQ(set_error({"plant={stiffness=10}"}).first, "plant");
    EXPECT_NE(set_error({"plant={stiffness=10}"}).second.find("set one key, such as plant.stiffness"), std::string::npos);
    EXPECT_EQ(set_error({"sim=1"}).first, "sim");
    const auto sc = with_sets(base, {"plant.stiffness=10"});  // the section's other keys stay
    EXPECT_EQ(sc.plant.link_inertia, 0.5);
    EXPECT_EQ(sc.plant.stiffness, 10.0);
    EXPECT_EQ(set_error({"plant.stiffness={a=1}"}).first, "plant.stiffness");
}

TEST(CliInput, SetKeysHaveOneDotOrAreTopLevel) {
    const std::string rule = "must be a key such as plant.stiffness or name";
    for (const std::string key : {"a.b.c", ".stiffness", "plant.", "foo", "plant..stiffness", ""}) {
        const auto e = set_error({key + "=1"});
        EXPECT_EQ(e.second, rule) << key;
        EXPECT_EQ(e.first, key.empty() ? "--set" : key);
    }
    EXPECT_EQ(set_error({"plnt.stiffness=1"}), std::make_pair(std::string("plnt.stiffness"), std::string("unknown key")));
    EXPECT_EQ(set_error({"plant.stifness=1"}), std::make_pair(std::string("plant.stifness"), std::string("unknown key")));
    EXPECT_EQ(set_error({"name.x=1"}).first, "name.x");
}

TEST(CliInput, TheSpecInvalidCasesNameTheirKeyThroughTheReader) {
    const auto cases = flexarm::test::read_json("invalid/cases.json")["cases"];
    for (const auto& c : cases) {
        const auto e = error_of(c["overlay"].dump());
        EXPECT_NE(e.first.find(c["key"].get<std::string>()), std::string::npos) << c["name"] << ": " << e.first << ": " << e.second;
    }
}

TEST(FuzzReader, PrintsOneOutcomeLinePerFile) {
    TempDir t("fuzz");
    write_file(t / "a_ok.json", "{\"plant\": {\"stiffness\": 30}}");
    write_file(t / "b_bad.TOML", "[plant]\nstiffness = -1\n");
    write_file(t / "c_dup.json", "{\"plant\": {\"stiffness\": 30, \"stiffness\": 1}}");
    write_file(t / "d_deep.toml", "x = " + std::string(100000, '[') + std::string(100000, ']') + "\n");
    write_file(t / "e_garbage.json", std::string("\xff\xfe{\0\x01", 5));
    write_file(t / "ignored.txt", "{}");
    const auto o = flexarm::test::Process(FLEXARM_FUZZ_READER, {t.path().string()}).wait(60);
    ASSERT_EQ(o.status, 0) << o.err;
    const auto lines = lines_of(o.out);
    ASSERT_EQ(lines.size(), 5u) << o.out;
    EXPECT_EQ(lines[0], "a_ok.json\tok");
    EXPECT_EQ(lines[1], "b_bad.TOML\tinvalid plant.stiffness: must be > 0 (got -1)");
    EXPECT_EQ(lines[2], "c_dup.json\tinvalid plant.stiffness: duplicate key");
    EXPECT_EQ(lines[3], "d_deep.toml\tinvalid d_deep.toml: nested deeper than 64 levels");
    EXPECT_TRUE(starts(lines[4], "e_garbage.json\tinvalid e_garbage.json: is not valid JSON")) << lines[4];
    const std::string docs = std::string("{}") + '\0' + "{\"plant\": 1}" + '\0' + "[";
    write_file(t / "stdin", docs);
    // --stdin: NUL-separated documents
    flexarm::test::TempDir io("fuzz-stdin");
    const std::string cmd = std::string(FLEXARM_FUZZ_READER) + " --stdin json < " + (t / "stdin").string() + " > " + (io / "out").string();
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const auto l2 = lines_of(flexarm::test::slurp(io / "out"));
    ASSERT_EQ(l2.size(), 3u);
    EXPECT_EQ(l2[0], "0\tok");
    EXPECT_EQ(l2[1], "1\tinvalid plant: must be a table of keys");
    EXPECT_TRUE(starts(l2[2], "2\tinvalid document 2: is not valid JSON")) << l2[2];
}

}  // namespace
