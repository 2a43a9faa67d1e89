function b = fxt_compiled_backends()
%FXT_COMPILED_BACKENDS  The compiled backends that are built: 'oct' is required in
%   Octave (test.sh builds it); 'mex' is tested when it is there.
b = {};
if exist('OCTAVE_VERSION', 'builtin')
    fxt_true(exist('flexarm_simulate_oct', 'file') == 3, ...
        'flexarm_simulate_oct is not built: run flexarm_build (test.sh does)');
    b{end + 1} = 'oct';
end
if exist('flexarm_simulate_mex', 'file') == 3
    b{end + 1} = 'mex';
end
fxt_true(~isempty(b), 'no compiled backend is built: run flexarm_build');
end
