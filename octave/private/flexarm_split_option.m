function [opt, val, has_val] = flexarm_split_option(a)
%FLEXARM_SPLIT_OPTION  '--out=DIR' -> ('--out', 'DIR', true); anything else -> (a, '', false) (internal).
opt = a;
val = '';
has_val = false;
if numel(a) > 2 && strncmp(a, '--', 2)
    eq = find(a == '=', 1);
    if ~isempty(eq)
        opt = a(1:eq - 1);
        val = a(eq + 1:end);
        has_val = true;
    end
end
end
