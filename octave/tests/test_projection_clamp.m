function test_projection_clamp()
%TEST_PROJECTION_CLAMP  Proj(v, r, [lo, hi]) truth table, the clamp after each step
%   (NaN kept), and the bounds holding in a run whose estimate hits them.
lo = 0.05; hi = 2;
cases = [ ...  % value, rate, expected
    1.00, -0.3, -0.3;  1.00, 0.3, 0.3;   % inside: unchanged
    0.05, -0.3, 0;     0.05, 0.3, 0.3;   % at lo: no further decrease
    0.01, -0.3, 0;     0.01, 0.3, 0.3;   % below lo
    2.00, 0.3, 0;      2.00, -0.3, -0.3; % at hi: no further increase
    3.00, 0.3, 0;      3.00, -0.3, -0.3; % above hi
    0.05, 0, 0;        2.00, 0, 0];
got = flexarm_projection(cases(:, 1), cases(:, 2), lo, hi);
fxt_close('projection truth table', got, cases(:, 3), 0);
for i = 1:size(cases, 1)
    fxt_close(sprintf('projection scalar case %d', i), flexarm_projection(cases(i, 1), cases(i, 2), lo, hi), cases(i, 3), 0);
end

fxt_close('clamp', flexarm_clamp([-1, 0.05, 1, 2, 5], lo, hi), [lo, 0.05, 1, 2, hi], 0);
fxt_true(isnan(flexarm_clamp(NaN, lo, hi)), 'clamp turned NaN into a number (would hide a divergence)');

% Estimate at its lower bound with a rate that pushes it down: the step keeps it there.
sc = flexarm_validate(flexarm_set(flexarm_default_scenario(), 'initial.J_hat', 0.05));
r0 = flexarm_reference(sc.reference, 0);
x0 = [0.5, 0, 0, 0, 0.05, 0.02];   % e > 0, s > 0, q_ddot_r > 0: the rate is negative
c = flexarm_controller(sc, r0, x0);
raw = -sc.adaptation.gamma_J * c.q_ddot_r * c.filtered_error;
fxt_true(raw < 0, 'test setup: the unprojected J_hat rate should be negative here (got %g)', raw);
fxt_close('projected J_hat rate at the lower bound', c.J_hat_rate, 0, 0);
x1 = flexarm_rk4_step(sc, 0, x0, sc.sim.dt);
fxt_true(x1(5) >= 0.05, 'J_hat left its lower bound: %.17g', x1(5));

% A run whose estimate runs into the upper bound: clamped exactly, never beyond.
sc = flexarm_default_scenario();
sc = flexarm_set(sc, 'adaptation.J_bounds', [0.05, 0.2]);
sc = flexarm_set(sc, 'adaptation.gamma_J', 4);
sc = flexarm_set(sc, 'sim.t_final', 3);
backends = [{'m'}, fxt_compiled_backends()];
for b = 1:numel(backends)
    res = flexarm_simulate(sc, backends{b});
    what = sprintf('J_bounds [0.05, 0.2] [%s]', backends{b});
    J = res.trace.J_hat;
    fxt_true(all(J >= 0.05 & J <= 0.2), '%s: J_hat left its bounds (min %.17g, max %.17g)', what, min(J), max(J));
    fxt_true(any(J == 0.2), '%s: J_hat never reached its upper bound (max %.17g); the test does not test the clamp', ...
        what, max(J));
    if b == 1
        ref = res;
    else
        fxt_close([what ' vs m'], J, ref.trace.J_hat, 1e-12);
    end
end
end
