function test_stop_rules()
%TEST_STOP_RULES  Deflection limit and divergence stop the run after the step that
%   broke the rule: the trace ends with the last good sample, stop_time is the time
%   of the failing sample; every backend agrees.
backends = [{'m'}, fxt_compiled_backends()];
lim = 0.004;
sc = flexarm_set(flexarm_default_scenario(), 'limits.max_deflection', lim);
sc = flexarm_validate(sc);
for b = 1:numel(backends)
    res = flexarm_simulate(sc, backends{b});
    s = res.summary;
    what = sprintf('deflection limit %g [%s]', lim, backends{b});
    fxt_true(strcmp(s.status, 'deflection_limit'), '%s: status %s', what, s.status);
    fxt_true(strcmp(s.reason, '|theta - q| exceeds limits.max_deflection'), '%s: reason %s', what, s.reason);
    n = numel(res.trace.t);
    fxt_true(s.steps == n - 1 && s.steps > 0 && s.steps < 24000, '%s: steps %d with %d samples', what, s.steps, n);
    fxt_close([what ': stop_time'], s.stop_time, (s.steps + 1) * sc.sim.dt, 1e-15);
    d = abs(res.trace.theta - res.trace.q);
    fxt_true(all(d <= lim), '%s: a sample in the trace breaks the limit (%.17g)', what, max(d));
    x = [s.q_final, s.q_dot_final, s.theta_final, s.theta_dot_final, s.J_hat_final, s.b_hat_final];
    fxt_close([what ': q_final is the last sample'], s.q_final, res.trace.q(end), 0);
    xn = flexarm_rk4_step(sc, s.steps * sc.sim.dt, x, sc.sim.dt);
    fxt_true(abs(xn(3) - xn(1)) > lim, '%s: the step after the trace does not break the limit', what);
    e = res.trace.error;
    fxt_close([what ': rms over the kept samples'], s.rms_error, sqrt(mean(e .^ 2)), 1e-15);
    if b == 1
        ref = res;
    else
        fxt_compare_summary([what ' vs m'], s, ref.summary, 1e-12);
    end
end

% A motor servo far too stiff for dt: RK4 blows up to Inf/NaN.
sc = flexarm_set(flexarm_default_scenario(), 'controller.k_pm', 1e7);
sc = flexarm_set(sc, 'sim.t_final', 1);
for b = 1:numel(backends)
    res = flexarm_simulate(sc, backends{b});
    s = res.summary;
    what = sprintf('divergence [%s]', backends{b});
    fxt_true(strcmp(s.status, 'diverged') && strcmp(s.reason, 'non-finite state'), '%s: status %s (%s)', what, s.status, s.reason);
    fxt_true(s.steps < 2000 && s.steps == numel(res.trace.t) - 1, '%s: steps %d', what, s.steps);
    fxt_close([what ': stop_time'], s.stop_time, (s.steps + 1) * 5e-4, 1e-15);
    for j = 1:numel(res.columns)
        fxt_true(all(isfinite(res.trace.(res.columns{j}))), '%s: non-finite value in column %s', what, res.columns{j});
    end
    fxt_true(isfinite(s.q_final) && isfinite(s.theta_dot_final), '%s: summary state not finite', what);
    if b == 1
        ref = res;
    else
        fxt_true(s.steps == ref.summary.steps, '%s: stops after %d steps, m after %d', what, s.steps, ref.summary.steps);
    end
end
end
