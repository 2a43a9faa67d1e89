function [xdot, c] = flexarm_dynamics(sc, r, x)
%FLEXARM_DYNAMICS  Closed-loop derivative of the flexible-joint plant (lesson section 4).
%   XDOT = FLEXARM_DYNAMICS(SC, R, X): plant
%       q''     = (tau_s - b_l q') / J_l
%       theta'' = (u - b_m theta' - tau_s) / J_m,   tau_s = K (theta - q)
%   under the controller of FLEXARM_CONTROLLER, plus the projected update laws.
%   R = [q_d, q_d', q_d''] and X = [q, q_dot, theta, theta_dot, J_hat, b_hat], one row
%   per sample; XDOT has the shape of X. [XDOT, C] also returns the controller signals.
p = sc.plant;
c = flexarm_controller(sc, r, x);
q_ddot = (c.elastic_torque - p.link_damping * x(:, 2)) / p.link_inertia;
theta_ddot = (c.motor_torque - p.motor_damping * x(:, 4) - c.elastic_torque) / p.motor_inertia;
xdot = [x(:, 2), q_ddot, x(:, 4), theta_ddot, c.J_hat_rate, c.b_hat_rate];
end
