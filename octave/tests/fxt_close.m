function fxt_close(what, got, want, tol)
%FXT_CLOSE  Fail unless |GOT - WANT| <= TOL everywhere (same size); WHAT names it.
%   The message gives the first entry that is off, its values and the difference.
if ~isequal(size(got), size(want))
    error('flexarm:test', '%s: size %s, expected %s', what, mat2str(size(got)), mat2str(size(want)));
end
d = abs(double(got) - double(want));
bad = find(~(d <= tol) & ~(isnan(got) & isnan(want)), 1);
if ~isempty(bad)
    error('flexarm:test', '%s: entry %d is %.17g, expected %.17g (|diff| %.3g > tol %.3g)', ...
        what, bad, got(bad), want(bad), d(bad), tol);
end
end
