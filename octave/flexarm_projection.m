function r = flexarm_projection(value, rate, low, high)
%FLEXARM_PROJECTION  Parameter projection that keeps an estimate inside [LOW, HIGH].
%   R = FLEXARM_PROJECTION(VALUE, RATE, LOW, HIGH) is RATE, except 0 where
%   (VALUE <= LOW and RATE < 0) or (VALUE >= HIGH and RATE > 0). Elementwise.
r = rate;
r((value <= low & rate < 0) | (value >= high & rate > 0)) = 0;
end
