function res = flexarm_simulate(sc, varargin)
%FLEXARM_SIMULATE  Run a scenario on the canonical grid of spec/SEMANTICS.md.
%   RES = FLEXARM_SIMULATE(SC) validates SC, then takes exactly N = round(t_final/dt)
%   classical RK4 steps on t_k = k*dt, clamping J_hat and b_hat after each step and
%   stopping at the first non-finite state (status 'diverged') or, when
%   limits.max_deflection > 0, at the first |theta - q| above it ('deflection_limit').
%   RES = FLEXARM_SIMULATE(SC, BACKEND) or FLEXARM_SIMULATE(SC, 'backend', BACKEND):
%     'auto' (default) compiled if built (flexarm_simulate_oct in Octave,
%            flexarm_simulate_mex in MATLAB or Octave), else 'm';
%     'oct'  the C++ core through flexarm_simulate_oct (build with flexarm_build);
%     'mex'  the C++ core through the MEX gateway flexarm_simulate_mex;
%     'm'    the pure .m loop.
%
%   RES has fields
%     scenario  the validated scenario
%     backend   'oct', 'mex' or 'm'
%     columns   1x13 cell: t q q_ref theta J_hat b_hat error (the CSV seed columns),
%               then q_dot theta_dot filtered_error elastic_torque desired_torque
%               motor_torque
%     trace     struct with one column vector per name, one row per sample
%     summary   status, reason, stop_time, steps, rms_error, max_abs_error, J_hat_final,
%               b_hat_final, q_final, q_dot_final, theta_final, theta_dot_final
%   The trace ends with the last sample that passed the checks.

backend = 'auto';
if numel(varargin) == 1
    backend = varargin{1};
elseif numel(varargin) >= 2
    for i = 1:2:numel(varargin)
        switch lower(varargin{i})
            case 'backend'
                backend = varargin{i + 1};
            otherwise
                error('flexarm:usage', 'flexarm_simulate: unknown option ''%s''', varargin{i});
        end
    end
end
sc = flexarm_validate(sc);
is_octave = exist('OCTAVE_VERSION', 'builtin') ~= 0;
backend = lower(backend);
if strcmp(backend, 'auto')
    if is_octave && exist('flexarm_simulate_oct', 'file') == 3
        backend = 'oct';
    elseif exist('flexarm_simulate_mex', 'file') == 3
        backend = 'mex';
    else
        backend = 'm';
    end
end

columns = {'t', 'q', 'q_ref', 'theta', 'J_hat', 'b_hat', 'error', 'q_dot', 'theta_dot', ...
    'filtered_error', 'elastic_torque', 'desired_torque', 'motor_torque'};
switch backend
    case {'oct', 'mex'}
        if strcmp(backend, 'oct')
            if exist('flexarm_simulate_oct', 'file') ~= 3
                error('flexarm:backend', 'flexarm_simulate: the oct backend is not built (run flexarm_build)');
            end
            out = flexarm_simulate_oct(sc);
        else
            if exist('flexarm_simulate_mex', 'file') ~= 3
                error('flexarm:backend', 'flexarm_simulate: the mex backend is not built (run flexarm_build)');
            end
            out = flexarm_simulate_mex(sc);
        end
        trace = out.trace;
        summary = out.summary;
    case 'm'
        [X, status, reason, last] = flexarm_simulate_m(sc);
        dt = sc.sim.dt;
        t = (0:last)' * dt;
        R = flexarm_reference(sc.reference, t);
        c = flexarm_controller(sc, R, X);
        trace = struct();
        trace.t = t;
        trace.q = X(:, 1);
        trace.q_ref = c.q_ref;
        trace.theta = X(:, 3);
        trace.J_hat = X(:, 5);
        trace.b_hat = X(:, 6);
        trace.error = c.error;
        trace.q_dot = X(:, 2);
        trace.theta_dot = X(:, 4);
        trace.filtered_error = c.filtered_error;
        trace.elastic_torque = c.elastic_torque;
        trace.desired_torque = c.desired_torque;
        trace.motor_torque = c.motor_torque;
        if strcmp(status, 'ok')
            stop_time = round(sc.sim.t_final / dt) * dt;
        else
            stop_time = (last + 1) * dt;
        end
        xf = X(end, :);
        summary = struct();
        summary.status = status;
        summary.reason = reason;
        summary.stop_time = stop_time;
        summary.steps = last;
        summary.rms_error = sqrt(sum(c.error .^ 2) / numel(c.error));
        summary.max_abs_error = max(abs(c.error));
        summary.J_hat_final = xf(5);
        summary.b_hat_final = xf(6);
        summary.q_final = xf(1);
        summary.q_dot_final = xf(2);
        summary.theta_final = xf(3);
        summary.theta_dot_final = xf(4);
    otherwise
        error('flexarm:usage', 'flexarm_simulate: unknown backend ''%s'' (auto, oct, mex or m)', backend);
end
res = struct();
res.scenario = sc;
res.backend = backend;
res.columns = columns;
res.trace = trace;
res.summary = summary;
end
