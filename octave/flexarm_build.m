function built = flexarm_build(varargin)
%FLEXARM_BUILD  Compile the C++ backends of FLEXARM_SIMULATE from cpp/include/flexarm.
%   FLEXARM_BUILD() in Octave builds flexarm_simulate_oct.oct (mkoctfile) and
%   flexarm_simulate_mex.mex (mkoctfile --mex); in MATLAB it builds
%   flexarm_simulate_mex.<mexext> (mex). Outputs go next to this file.
%   FLEXARM_BUILD('oct') or FLEXARM_BUILD('mex') builds only that one.
%   BUILT lists the files built. Errors (identifier flexarm:build) when a compile fails.

here = fileparts(mfilename('fullpath'));
inc = fullfile(here, '..', 'cpp', 'include');
% The core's headers need Eigen (Debian: libeigen3-dev; else set FLEXARM_EIGEN_INCLUDE).
eigen = getenv('FLEXARM_EIGEN_INCLUDE');
if isempty(eigen)
    eigen = '/usr/include/eigen3';
end
if exist(fullfile(inc, 'flexarm', 'flexarm.hpp'), 'file') ~= 2
    error('flexarm:build', 'flexarm_build: the C++ core is not at %s', inc);
end
is_octave = exist('OCTAVE_VERSION', 'builtin') ~= 0;
targets = varargin;
if isempty(targets)
    if is_octave
        targets = {'oct', 'mex'};
    else
        targets = {'mex'};
    end
end
built = {};
clear('flexarm_simulate_oct', 'flexarm_simulate_mex');   % unload before overwriting
old = pwd();
cleanup = onCleanup(@() cd(old));
cd(here);   % mkoctfile and mex leave object files in the working folder
% The core's simulation loops and decompositions are compiled once (cpp/src/compiled_core.cpp) and
% linked into each gateway, which sees them as declarations (FLEXARM_COMPILED_CORE): compiling the
% header-only core into every gateway cost most of the build.
core_src = fullfile(here, '..', 'cpp', 'src', 'compiled_core.cpp');
core_obj = fullfile(here, 'flexarm_simulate_core.o');
flags = {'-O2', '-DFLEXARM_COMPILED_CORE', ['-I' inc], ['-I' eigen]};
if is_octave && isempty(getenv('CXXFLAGS'))
    % mkoctfile adds its own CXXFLAGS, Debian's with -g: debug information makes the core's compile
    % slower, up to about twice (compiled_core.cpp, four pairs back to back: 58-155 s of CPU with -g,
    % 33-67 s without; its object 99 MB against 1.2 MB), and the gateways are not debugged here. A
    % CXXFLAGS of the caller's own is left as it is.
    cxxflags = regexprep(strtrim(mkoctfile('-p', 'CXXFLAGS')), '(^|\s)-g\S*', ' ');
    setenv('CXXFLAGS', strtrim(cxxflags));
    restore_flags = onCleanup(@() unsetenv('CXXFLAGS'));
end
if is_octave
    [output, status] = mkoctfile('-c', flags{:}, '-o', core_obj, core_src);
    if status ~= 0
        error('flexarm:build', 'flexarm_build: compiling %s failed:\n%s', core_src, output);
    end
end
for i = 1:numel(targets)
    switch targets{i}
        case 'oct'
            if ~is_octave
                error('flexarm:build', 'flexarm_build: .oct files are for Octave; use ''mex'' in MATLAB');
            end
            src = fullfile(here, 'flexarm_simulate_oct.cc');
            out = fullfile(here, 'flexarm_simulate_oct.oct');
            [output, status] = mkoctfile(flags{:}, '-s', '-o', out, src, core_obj);
        case 'mex'
            src = fullfile(here, 'flexarm_simulate_mex.cpp');
            if is_octave
                out = fullfile(here, 'flexarm_simulate_mex.mex');
                [output, status] = mkoctfile('--mex', flags{:}, '-s', '-o', out, src, core_obj);
            else
                out = fullfile(here, ['flexarm_simulate_mex.' mexext()]);
                output = '';
                status = 0;
                try
                    mex('-DFLEXARM_COMPILED_CORE', ['-I' inc], ['-I' eigen], 'CXXFLAGS=$CXXFLAGS -std=c++17', '-outdir', here, src, core_src);
                catch err
                    output = err.message;
                    status = 1;
                end
            end
        otherwise
            error('flexarm:build', 'flexarm_build: unknown target ''%s'' (oct or mex)', targets{i});
    end
    if status ~= 0
        error('flexarm:build', 'flexarm_build: compiling %s failed:\n%s', src, output);
    end
    built{end + 1} = out; %#ok<AGROW>
    fprintf('flexarm_build: built %s\n', out);
end
objs = dir(fullfile(here, 'flexarm_simulate_*.o'));   % the gateways' and the core's
for i = 1:numel(objs)
    delete(fullfile(here, objs(i).name));
end
if nargout == 0
    clear built;
end
end
