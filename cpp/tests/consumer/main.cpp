// Exits 0 when the installed headers reproduce the lesson's benchmark figures.
#include <cmath>
#include <cstdio>

#include <flexarm/flexarm.hpp>

int main() {
    flexarm::Scenario sc;
    sc.validate();
    const auto s = flexarm::simulate(sc).summary;
    std::printf("consumer: RMS %.6f rad, J_hat %.6f, b_hat %.6f\n", s.rms_error, s.J_hat_final, s.b_hat_final);
    const bool ok = std::fabs(s.rms_error - 0.005961) < 5e-7 && std::fabs(s.J_hat_final - 0.237432) < 5e-7 &&
                    std::fabs(s.b_hat_final - 0.026717) < 5e-7;
    return ok ? 0 : 1;
}
