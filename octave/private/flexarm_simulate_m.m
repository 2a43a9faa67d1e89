function [X, status, reason, last] = flexarm_simulate_m(sc)
%FLEXARM_SIMULATE_M  Pure .m RK4 loop of FLEXARM_SIMULATE (internal).
%   [X, STATUS, REASON, LAST] = FLEXARM_SIMULATE_M(SC) for a validated scenario returns
%   the states of samples 0..LAST as the rows of X (columns q, q_dot, theta,
%   theta_dot, J_hat, b_hat). The arithmetic is that of FLEXARM_RK4_STEP written out
%   on local scalars: no struct lookups, calls or allocation inside the loop. The
%   reference is evaluated ahead, vectorised, for blocks of steps.

% Parameters as plain local scalars.
Jl = sc.plant.link_inertia;   bl = sc.plant.link_damping;
Jm = sc.plant.motor_inertia;  bm = sc.plant.motor_damping;
K = sc.plant.stiffness;
lam = sc.controller.lambda;   ks = sc.controller.k_s;
kpm = sc.controller.k_pm;     kdm = sc.controller.k_dm;
gJ = sc.adaptation.gamma_J;   gb = sc.adaptation.gamma_b;
Jlo = sc.adaptation.J_bounds(1);  Jhi = sc.adaptation.J_bounds(2);
blo = sc.adaptation.b_bounds(1);  bhi = sc.adaptation.b_bounds(2);
dt = sc.sim.dt;
half = 0.5 * dt;
dt6 = dt / 6;
lim = sc.limits.max_deflection;
use_lim = lim > 0;
n = round(sc.sim.t_final / dt);
ref = sc.reference;

q = sc.initial.state(1);  qd = sc.initial.state(2);
th = sc.initial.state(3); thd = sc.initial.state(4);
J = sc.initial.J_hat;     b = sc.initial.b_hat;

X = zeros(6, n + 1);
X(:, 1) = [q; qd; th; thd; J; b];
status = 'ok';
reason = '';
last = n;
block = 8192;
k0 = 0;
while k0 < n
    k1e = min(n, k0 + block);
    tk = (k0:k1e - 1)' * dt;
    [A0, B0, C0] = flexarm_reference(ref, tk);          % at t_k
    [Ah, Bh, Ch] = flexarm_reference(ref, tk + half);   % at t_k + dt/2 (k2 and k3)
    [A1, B1, C1] = flexarm_reference(ref, tk + dt);     % at t_k + dt
    for i = 1:(k1e - k0)
        % ---- k1 = f(t_k, x)
        rq = A0(i); rqd = B0(i); rqdd = C0(i);
        e = q - rq;
        qdr = rqd - lam * e;
        qddr = rqdd - lam * (qd - rqd);
        s = qd - qdr;
        taus = K * (th - q);
        tsd = J * qddr + b * qdr - ks * s;
        u = taus - kpm * (th - (q + tsd / K)) - kdm * (thd - qdr);
        a1q = (taus - bl * qd) / Jl;
        a1t = (u - bm * thd - taus) / Jm;
        r1J = -gJ * qddr * s;
        if (J <= Jlo && r1J < 0) || (J >= Jhi && r1J > 0), r1J = 0; end
        r1b = -gb * qdr * s;
        if (b <= blo && r1b < 0) || (b >= bhi && r1b > 0), r1b = 0; end
        % ---- k2 = f(t_k + dt/2, x + dt/2 k1)
        q2 = q + half * qd;  qd2 = qd + half * a1q;
        th2 = th + half * thd;  thd2 = thd + half * a1t;
        J2 = J + half * r1J;  b2 = b + half * r1b;
        rq = Ah(i); rqd = Bh(i); rqdd = Ch(i);
        e = q2 - rq;
        qdr = rqd - lam * e;
        qddr = rqdd - lam * (qd2 - rqd);
        s = qd2 - qdr;
        taus = K * (th2 - q2);
        tsd = J2 * qddr + b2 * qdr - ks * s;
        u = taus - kpm * (th2 - (q2 + tsd / K)) - kdm * (thd2 - qdr);
        a2q = (taus - bl * qd2) / Jl;
        a2t = (u - bm * thd2 - taus) / Jm;
        r2J = -gJ * qddr * s;
        if (J2 <= Jlo && r2J < 0) || (J2 >= Jhi && r2J > 0), r2J = 0; end
        r2b = -gb * qdr * s;
        if (b2 <= blo && r2b < 0) || (b2 >= bhi && r2b > 0), r2b = 0; end
        % ---- k3 = f(t_k + dt/2, x + dt/2 k2)
        q3 = q + half * qd2;  qd3 = qd + half * a2q;
        th3 = th + half * thd2;  thd3 = thd + half * a2t;
        J3 = J + half * r2J;  b3 = b + half * r2b;
        e = q3 - rq;
        qdr = rqd - lam * e;
        qddr = rqdd - lam * (qd3 - rqd);
        s = qd3 - qdr;
        taus = K * (th3 - q3);
        tsd = J3 * qddr + b3 * qdr - ks * s;
        u = taus - kpm * (th3 - (q3 + tsd / K)) - kdm * (thd3 - qdr);
        a3q = (taus - bl * qd3) / Jl;
        a3t = (u - bm * thd3 - taus) / Jm;
        r3J = -gJ * qddr * s;
        if (J3 <= Jlo && r3J < 0) || (J3 >= Jhi && r3J > 0), r3J = 0; end
        r3b = -gb * qdr * s;
        if (b3 <= blo && r3b < 0) || (b3 >= bhi && r3b > 0), r3b = 0; end
        % ---- k4 = f(t_k + dt, x + dt k3)
        q4 = q + dt * qd3;  qd4 = qd + dt * a3q;
        th4 = th + dt * thd3;  thd4 = thd + dt * a3t;
        J4 = J + dt * r3J;  b4 = b + dt * r3b;
        rq = A1(i); rqd = B1(i); rqdd = C1(i);
        e = q4 - rq;
        qdr = rqd - lam * e;
        qddr = rqdd - lam * (qd4 - rqd);
        s = qd4 - qdr;
        taus = K * (th4 - q4);
        tsd = J4 * qddr + b4 * qdr - ks * s;
        u = taus - kpm * (th4 - (q4 + tsd / K)) - kdm * (thd4 - qdr);
        a4q = (taus - bl * qd4) / Jl;
        a4t = (u - bm * thd4 - taus) / Jm;
        r4J = -gJ * qddr * s;
        if (J4 <= Jlo && r4J < 0) || (J4 >= Jhi && r4J > 0), r4J = 0; end
        r4b = -gb * qdr * s;
        if (b4 <= blo && r4b < 0) || (b4 >= bhi && r4b > 0), r4b = 0; end
        % ---- combine, clamp (NaN stays NaN), check
        qn = q + dt6 * (qd + 2 * qd2 + 2 * qd3 + qd4);
        qdn = qd + dt6 * (a1q + 2 * a2q + 2 * a3q + a4q);
        thn = th + dt6 * (thd + 2 * thd2 + 2 * thd3 + thd4);
        thdn = thd + dt6 * (a1t + 2 * a2t + 2 * a3t + a4t);
        Jn = J + dt6 * (r1J + 2 * r2J + 2 * r3J + r4J);
        bn = b + dt6 * (r1b + 2 * r2b + 2 * r3b + r4b);
        if Jn < Jlo, Jn = Jlo; elseif Jn > Jhi, Jn = Jhi; end
        if bn < blo, bn = blo; elseif bn > bhi, bn = bhi; end
        % A NaN or Inf entry makes the sum non-finite; only then test each entry (a sum
        % of finite entries can overflow too, so the entries decide).
        if ~(abs(qn + qdn + thn + thdn + Jn + bn) < Inf) && ...
                ~(abs(qn) < Inf && abs(qdn) < Inf && abs(thn) < Inf && abs(thdn) < Inf && abs(Jn) < Inf && abs(bn) < Inf)
            status = 'diverged';
            reason = 'non-finite state';
            last = k0 + i - 1;
            X = X(:, 1:last + 1)';
            return;
        end
        if use_lim && abs(thn - qn) > lim
            status = 'deflection_limit';
            reason = '|theta - q| exceeds limits.max_deflection';
            last = k0 + i - 1;
            X = X(:, 1:last + 1)';
            return;
        end
        q = qn; qd = qdn; th = thn; thd = thdn; J = Jn; b = bn;
        X(:, k0 + i + 1) = [q; qd; th; thd; J; b];
    end
    k0 = k1e;
end
X = X';
end
