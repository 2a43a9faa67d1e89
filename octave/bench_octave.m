function timing = bench_octave(repeats)
%BENCH_OCTAVE  Time the 24,000-step benchmark on each backend and print the ratios.
%   BENCH_OCTAVE() runs spec/scenarios/json/benchmark.json (12 s at dt = 5e-4) with
%     m         the optimised pure .m loop (best of REPEATS runs, default 3)
%     oct, mex  the compiled C++ core, when built (best of 10*REPEATS runs)
%     readable  a loop of flexarm_rk4_step calls, the textbook .m form, timed on the
%               first 2,400 steps and scaled to 24,000
%   and prints seconds per run and the speed-up of each over the .m loop.
%   TIMING is a struct with the seconds of each (NaN when not available).
if nargin < 1
    repeats = 3;
end
here = fileparts(mfilename('fullpath'));
file = fullfile(here, '..', 'spec', 'scenarios', 'json', 'benchmark.json');
if exist(file, 'file') == 2
    sc = flexarm_validate(flexarm_load_scenario(file));
else
    sc = flexarm_validate(flexarm_default_scenario());
end
n = round(sc.sim.t_final / sc.sim.dt);

timing = struct('steps', n, 'm', NaN, 'oct', NaN, 'mex', NaN, 'readable', NaN);
timing.m = flexarm_best_of(@() flexarm_simulate(sc, 'm'), repeats);
if exist('OCTAVE_VERSION', 'builtin') && exist('flexarm_simulate_oct', 'file') == 3
    timing.oct = flexarm_best_of(@() flexarm_simulate(sc, 'oct'), 10 * repeats);
end
if exist('flexarm_simulate_mex', 'file') == 3
    timing.mex = flexarm_best_of(@() flexarm_simulate(sc, 'mex'), 10 * repeats);
end
part = round(n / 10);
x = [sc.initial.state, sc.initial.J_hat, sc.initial.b_hat];
t0 = tic;
for k = 0:part - 1
    x = flexarm_rk4_step(sc, k * sc.sim.dt, x, sc.sim.dt);
end
timing.readable = toc(t0) * n / part;

if exist('OCTAVE_VERSION', 'builtin')
    host = ['GNU Octave ' OCTAVE_VERSION];
else
    host = ['MATLAB ' version()];
end
fprintf('flexarm benchmark, %d RK4 steps, %s\n', n, host);
fprintf('  %-9s %9.4f s  (flexarm_rk4_step per step; scaled from %d steps)\n', 'readable', ...
    timing.readable, part);
fprintf('  %-9s %9.4f s  (%.1fx faster than the readable loop)\n', 'm', timing.m, timing.readable / timing.m);
names = {'oct', 'mex'};
for i = 1:numel(names)
    v = timing.(names{i});
    if isnan(v)
        fprintf('  %-9s %9s    (not built: run flexarm_build)\n', names{i}, '-');
    else
        fprintf('  %-9s %9.4f s  (%.0fx faster than the .m loop, %.0fx faster than the readable loop)\n', ...
            names{i}, v, timing.m / v, timing.readable / v);
    end
end
if nargout == 0
    clear timing;
end
end
