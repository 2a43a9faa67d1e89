function t = flexarm_best_of(fn, repeats)
%FLEXARM_BEST_OF  Shortest wall time of REPEATS calls of FN (internal, for BENCH_OCTAVE).
t = Inf;
for i = 1:repeats
    t0 = tic;
    fn();
    t = min(t, toc(t0));
end
end
