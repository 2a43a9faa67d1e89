function xn = flexarm_rk4_step(sc, t, x, dt)
%FLEXARM_RK4_STEP  One classical RK4 step of the benchmark, then the clamp.
%   XN = FLEXARM_RK4_STEP(SC, T, X, DT) advances the row state
%   X = [q, q_dot, theta, theta_dot, J_hat, b_hat] from T = k*dt to T + DT:
%     k1 = f(t, x), k2 = f(t + dt/2, x + dt/2 k1), k3 = f(t + dt/2, x + dt/2 k2),
%     k4 = f(t + dt, x + dt k3), xn = x + dt/6 (k1 + 2 k2 + 2 k3 + k4),
%   then clamps J_hat to adaptation.J_bounds and b_hat to adaptation.b_bounds (a NaN
%   stays NaN so that the divergence check sees it). This is the readable form; the
%   loop in FLEXARM_SIMULATE inlines the same arithmetic.
half = 0.5 * dt;
r0 = flexarm_reference(sc.reference, t);
rh = flexarm_reference(sc.reference, t + half);
r1 = flexarm_reference(sc.reference, t + dt);
x = reshape(x, 1, 6);
k1 = flexarm_dynamics(sc, r0, x);
k2 = flexarm_dynamics(sc, rh, x + half * k1);
k3 = flexarm_dynamics(sc, rh, x + half * k2);
k4 = flexarm_dynamics(sc, r1, x + dt * k3);
xn = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
xn(5) = flexarm_clamp(xn(5), sc.adaptation.J_bounds(1), sc.adaptation.J_bounds(2));
xn(6) = flexarm_clamp(xn(6), sc.adaptation.b_bounds(1), sc.adaptation.b_bounds(2));
end
