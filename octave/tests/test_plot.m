function note = test_plot()
%TEST_PLOT  flexarm_plot saves the five PNGs headless (skipped without a graphics
%   toolkit; test.sh installs gnuplot for Octave).
note = '';
if exist('OCTAVE_VERSION', 'builtin') && isempty(available_graphics_toolkits())
    note = 'skipped: no graphics toolkit (install gnuplot-nox)';
    return;
end
d = fxt_tempdir('plot');
res = flexarm_simulate(flexarm_set(flexarm_default_scenario(), 'limits.max_deflection', 0.02));
files = flexarm_plot(res, d);
names = {'tracking', 'estimates', 'error', 'deflection', 'motor_torque'};
fxt_true(numel(files) == numel(names), 'flexarm_plot returned %d files', numel(files));
for i = 1:numel(names)
    f = fullfile(d, [names{i} '.png']);
    info = dir(f);
    fxt_true(numel(info) == 1 && info.bytes > 1000, 'plot %s missing or empty', f);
    fid = fopen(f, 'r');
    magic = fread(fid, 4, 'uint8')';
    fclose(fid);
    fxt_true(isequal(magic, [137, 80, 78, 71]), '%s is not a PNG file', f);
end
fxt_true(isempty(get(0, 'children')), 'flexarm_plot left figures open');
rmdir(d, 's');
end
