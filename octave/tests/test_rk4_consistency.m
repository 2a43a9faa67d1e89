function test_rk4_consistency()
%TEST_RK4_CONSISTENCY  The inlined loop of the .m backend does exactly what the
%   readable flexarm_rk4_step / flexarm_dynamics / flexarm_reference do; the model
%   functions follow the equations of spec/SEMANTICS.md.
p = fxt_paths();
sc = flexarm_validate(flexarm_load_scenario(fullfile(p.scenarios, 'rich_excitation.json')));
n = 150;
sc.sim.t_final = n * sc.sim.dt;
res = flexarm_simulate(sc, 'm');
x = [sc.initial.state, sc.initial.J_hat, sc.initial.b_hat];
X = zeros(n + 1, 6);
X(1, :) = x;
for k = 0:n - 1
    x = flexarm_rk4_step(sc, k * sc.sim.dt, x, sc.sim.dt);
    X(k + 2, :) = x;
end
cols = {'q', 'q_dot', 'theta', 'theta_dot', 'J_hat', 'b_hat'};
for j = 1:6
    fxt_close(['rk4_step vs .m loop: ' cols{j}], res.trace.(cols{j}), X(:, j), 1e-14);
end

% Reference and its derivatives by hand, and against finite differences.
t = 0.7;
ref = sc.reference;
q = ref.offset; qd = 0; qdd = 0;
for i = 1:numel(ref.amplitudes)
    a = ref.amplitudes(i); w = ref.frequencies(i); ph = ref.phases(i);
    q = q + a * sin(w * t + ph);
    qd = qd + a * w * cos(w * t + ph);
    qdd = qdd - a * w ^ 2 * sin(w * t + ph);
end
[r1, r2, r3] = flexarm_reference(sc, t);
fxt_close('reference q_d', r1, q, 1e-15);
fxt_close('reference q_d''', r2, qd, 1e-14);
fxt_close('reference q_d''''', r3, qdd, 1e-13);
h = 1e-5;
R = flexarm_reference(ref, [t - h; t; t + h]);
fxt_close('reference q_d'' by differences', (R(3, 1) - R(1, 1)) / (2 * h), R(2, 2), 1e-8);
fxt_close('reference q_d'''' by differences', (R(3, 2) - R(1, 2)) / (2 * h), R(2, 3), 1e-8);
ref.phases = zeros(1, 0);
fxt_close('empty phases are zeros', flexarm_reference(ref, t), ...
    flexarm_reference(setfield(ref, 'phases', zeros(1, 4)), t), 0);

% Closed-loop derivative at one state by hand.
x = [0.1, -0.2, 0.13, 0.4, 0.3, 0.05];
r = [0.12, 0.5, -0.3];
[xdot, c] = flexarm_dynamics(sc, r, x);
P = sc.plant; G = sc.controller; A = sc.adaptation;
e = x(1) - r(1); qdr = r(2) - G.lambda * e; qddr = r(3) - G.lambda * (x(2) - r(2)); s = x(2) - qdr;
taus = P.stiffness * (x(3) - x(1));
tsd = x(5) * qddr + x(6) * qdr - G.k_s * s;
thd = x(1) + tsd / P.stiffness;
u = taus - G.k_pm * (x(3) - thd) - G.k_dm * (x(4) - qdr);
want = [x(2), (taus - P.link_damping * x(2)) / P.link_inertia, x(4), ...
    (u - P.motor_damping * x(4) - taus) / P.motor_inertia, -A.gamma_J * qddr * s, -A.gamma_b * qdr * s];
fxt_close('closed-loop derivative', xdot, want, 1e-12);
fxt_close('controller motor torque', c.motor_torque, u, 1e-12);
fxt_close('controller filtered error', c.filtered_error, s, 0);
end
