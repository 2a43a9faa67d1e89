function [q_d, qd_d, qdd_d] = flexarm_reference(ref, t)
%FLEXARM_REFERENCE  Desired link trajectory and its first two derivatives.
%   [Q_D, QD_D, QDD_D] = FLEXARM_REFERENCE(REF, T) with
%       q_d   = offset + sum_i a_i sin(w_i t + phi_i)
%       q_d'  = sum_i a_i w_i cos(w_i t + phi_i)
%       q_d'' = -sum_i a_i w_i^2 sin(w_i t + phi_i)
%   REF is the reference section (or a whole scenario); T may be an array, the outputs
%   have its shape. Empty phases mean all phases are zero.
%   R = FLEXARM_REFERENCE(REF, T) with one output returns [q_d(:), qd_d(:), qdd_d(:)].
if isfield(ref, 'reference')
    ref = ref.reference;
end
a = ref.amplitudes;
w = ref.frequencies;
ph = ref.phases;
q_d = ref.offset + zeros(size(t));
qd_d = zeros(size(t));
qdd_d = zeros(size(t));
for i = 1:numel(a)
    if isempty(ph)
        arg = w(i) * t;
    else
        arg = w(i) * t + ph(i);
    end
    sn = sin(arg);
    cs = cos(arg);
    q_d = q_d + a(i) * sn;
    qd_d = qd_d + a(i) * w(i) * cs;
    qdd_d = qdd_d - a(i) * w(i) * w(i) * sn;
end
if nargout <= 1
    q_d = [q_d(:), qd_d(:), qdd_d(:)];
end
end
