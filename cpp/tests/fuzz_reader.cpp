// The scenario reader's fuzz harness: runs documents through the command line's reading and
// validation path (scenario_input.hpp: file rules, strict JSON or TOML, the description table,
// Scenario::validate) and prints one outcome line per document.
//   fuzz_reader DIR            every file of DIR whose name ends in .json or .toml (any case), in
//                              name order: "<filename>\t<outcome>"
//   fuzz_reader --stdin KIND   documents on standard input separated by NUL bytes, KIND json or
//                              toml: "<index>\t<outcome>", index from 0
//   fuzz_reader --set          --set texts (KEY=VALUE) on standard input separated by NUL bytes, each
//                              applied alone to the benchmark's scenario: "<index>\t<outcome>"
// An outcome is "ok", "invalid KEY: RULE" (what the command line reports with exit 2), or
// "internal ERROR" for any other exception (a defect of the reader: the command line would exit 1).
// Exit status 0 whatever the outcomes; 2 for a usage error or an unreadable DIR.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include <dirent.h>

#include "scenario_input.hpp"

namespace {

std::string one_line(std::string s) {
    for (char& c : s)
        if (c == '\n' || c == '\r' || c == '\t') c = ' ';
    return s;
}

template <typename Read>
std::string outcome(Read&& read) {
    try {
        flexarm::cli::scenario_from(read());
        return "ok";
    } catch (const flexarm::ValidationError& e) {
        return one_line("invalid " + std::string(e.what()));
    } catch (const std::exception& e) {
        return one_line("internal " + std::string(e.what()));
    } catch (...) {
        return "internal unknown exception";
    }
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 2 && std::string(argv[1]) == "--set") {
        const std::string all((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
        std::size_t start = 0, index = 0;
        while (start < all.size()) {
            auto end = all.find('\0', start);
            if (end == std::string::npos) end = all.size();
            const std::string assignment = all.substr(start, end - start);
            std::printf("%zu\t%s\n", index++, outcome([&] {
                nlohmann::json doc = nlohmann::json::object();
                flexarm::cli::apply_set(doc, assignment);
                return doc;
            }).c_str());
            start = end + 1;
        }
        return 0;
    }
    if (argc == 3 && std::string(argv[1]) == "--stdin") {
        const std::string kind_name = argv[2];
        if (kind_name != "json" && kind_name != "toml") {
            std::fprintf(stderr, "fuzz_reader: KIND must be json or toml\n");
            return 2;
        }
        const auto kind = kind_name == "json" ? flexarm::cli::FileKind::json : flexarm::cli::FileKind::toml;
        const std::string all((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
        std::size_t start = 0, index = 0;
        while (start <= all.size()) {
            auto end = all.find('\0', start);
            if (end == std::string::npos) end = all.size();
            if (end > start || end < all.size()) {
                const std::string doc = all.substr(start, end - start);
                const std::string name = "document " + std::to_string(index);
                std::printf("%zu\t%s\n", index, outcome([&] { return flexarm::cli::parse_document(doc, kind, name); }).c_str());
                ++index;
            }
            start = end + 1;
        }
        return 0;
    }
    if (argc != 2 || argv[1][0] == '-') {
        std::fprintf(stderr, "usage: fuzz_reader DIR | fuzz_reader --stdin json|toml | fuzz_reader --set\n");
        return 2;
    }
    const std::string dir = argv[1];
    std::vector<std::string> names;
    DIR* d = ::opendir(dir.c_str());
    if (!d) {
        std::perror(("fuzz_reader: " + dir).c_str());
        return 2;
    }
    while (const dirent* e = ::readdir(d)) {
        const std::string n = e->d_name;
        if (flexarm::cli::file_kind(n)) names.push_back(n);
    }
    ::closedir(d);
    std::sort(names.begin(), names.end());
    for (const auto& n : names) {
        const std::string path = dir + "/" + n;
        std::printf("%s\t%s\n", n.c_str(), outcome([&] { return flexarm::cli::read_scenario_file(path, n); }).c_str());
    }
    return 0;
}
