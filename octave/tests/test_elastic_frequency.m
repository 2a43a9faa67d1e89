function test_elastic_frequency()
%TEST_ELASTIC_FREQUENCY  omega_e = sqrt(K (1/J_m + 1/J_l)) against the eigenvalues of
%   the undamped two-inertia system, and the dt rule built on it.
sc = flexarm_default_scenario();
[w, h] = flexarm_elastic_frequency(sc);
fxt_close('benchmark omega_e', w, sqrt(40 * (1 / 0.05 + 1 / 0.35)), 1e-12);
fxt_close('benchmark h_max', h, 2 * pi / (20 * w), 1e-15);
fxt_close('benchmark omega_e, plant argument', flexarm_elastic_frequency(sc.plant), w, 0);
plants = [0.35, 0.05, 40; 0.35, 0.2, 40; 1, 1, 1; 0.01, 3, 1000; 2.5, 0.07, 10];
for i = 1:size(plants, 1)
    p = struct('link_inertia', plants(i, 1), 'motor_inertia', plants(i, 2), 'stiffness', plants(i, 3));
    % M x'' + S x = 0 with x = [q; theta]: the eigenvalues of M \ S are 0 and omega_e^2.
    M = diag([p.link_inertia, p.motor_inertia]);
    S = p.stiffness * [1, -1; -1, 1];
    ev = sort(eig(M \ S));
    fxt_close(sprintf('plant %d: zero mode', i), ev(1), 0, 1e-9 * ev(2));
    fxt_close(sprintf('plant %d: omega_e vs eig', i), flexarm_elastic_frequency(p), sqrt(ev(2)), 1e-10 * sqrt(ev(2)));
end
% dt just inside the rule is accepted, just outside rejected.
n = 1000;
dt_ok = h * 0.999;
sc_ok = flexarm_set(flexarm_set(sc, 'sim.dt', dt_ok), 'sim.t_final', n * dt_ok);
flexarm_validate(sc_ok);
dt_bad = h * 1.001;
sc_bad = flexarm_set(flexarm_set(sc, 'sim.dt', dt_bad), 'sim.t_final', n * dt_bad);
fxt_error('dt above 2*pi/(20*omega_e)', @() flexarm_validate(sc_bad), 'flexarm:invalid', 'sim.dt: must resolve the elastic mode');
end
