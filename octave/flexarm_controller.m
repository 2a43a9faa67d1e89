function c = flexarm_controller(sc, r, x)
%FLEXARM_CONTROLLER  Adaptive outer loop and motor servo (lesson sections 4, 5).
%   C = FLEXARM_CONTROLLER(SC, R, X) for the reference R = [q_d, q_d', q_d''] and the
%   closed-loop state X = [q, q_dot, theta, theta_dot, J_hat, b_hat]; rows of R and X
%   are samples (vectorised). C is a struct of column vectors:
%     q_ref, error (e = q - q_d), q_dot_r, q_ddot_r, filtered_error (s),
%     elastic_torque (tau_s), desired_torque (tau_s_d), theta_d, motor_torque (u),
%     J_hat_rate, b_hat_rate (projected update laws).
g = sc.controller;
ad = sc.adaptation;
K = sc.plant.stiffness;
q = x(:, 1); q_dot = x(:, 2); theta = x(:, 3); theta_dot = x(:, 4);
J_hat = x(:, 5); b_hat = x(:, 6);

c = struct();
c.q_ref = r(:, 1);
c.error = q - r(:, 1);
e_dot = q_dot - r(:, 2);
c.q_dot_r = r(:, 2) - g.lambda * c.error;
c.q_ddot_r = r(:, 3) - g.lambda * e_dot;
c.filtered_error = q_dot - c.q_dot_r;
c.elastic_torque = K * (theta - q);
c.desired_torque = J_hat .* c.q_ddot_r + b_hat .* c.q_dot_r - g.k_s * c.filtered_error;
c.theta_d = q + c.desired_torque / K;
c.motor_torque = c.elastic_torque - g.k_pm * (theta - c.theta_d) - g.k_dm * (theta_dot - c.q_dot_r);
c.J_hat_rate = flexarm_projection(J_hat, -ad.gamma_J * c.q_ddot_r .* c.filtered_error, ...
    ad.J_bounds(1), ad.J_bounds(2));
c.b_hat_rate = flexarm_projection(b_hat, -ad.gamma_b * c.q_dot_r .* c.filtered_error, ...
    ad.b_bounds(1), ad.b_bounds(2));
end
