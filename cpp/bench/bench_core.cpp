// Times flexarm::simulate on a scenario (default: the benchmark) and prints the median in ms.
//   flexarm-bench [repeats]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "flexarm/flexarm.hpp"

int main(int argc, char** argv) {
    const int repeats = argc > 1 ? std::atoi(argv[1]) : 50;
    const flexarm::Scenario sc;  // the lesson's benchmark
    sc.validate();
    double sink = 0.0;
    std::vector<double> ms;
    for (int i = 0; i < repeats + 5; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const auto res = flexarm::simulate(sc);
        const auto t1 = std::chrono::steady_clock::now();
        sink += res.summary.rms_error;
        if (i >= 5) ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    std::printf("{\"implementation\": \"cpp\", \"steps\": %lld, \"median_ms\": %.6f, \"min_ms\": %.6f, \"repeats\": %d, \"check\": %.9f}\n",
                sc.steps(), ms[ms.size() / 2], ms.front(), repeats, sink / (repeats + 5));
    return 0;
}
