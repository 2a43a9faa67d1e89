function test_csv()
%TEST_CSV  Trace CSV: header (seed columns first, then the extras), one row per
%   sample, %.17g numbers that read back as the very same doubles, atomic write.
d = fxt_tempdir('csv');
p = fxt_paths();
sc = flexarm_set(flexarm_load_scenario(fullfile(p.scenarios, 'rich_excitation.json')), 'sim.t_final', 0.25);
res = flexarm_simulate(sc);
file = fullfile(d, 'trace.csv');
flexarm_write_csv(res, file);
text = fileread(file);
lines = strsplit(text, sprintf('\n'));
fxt_true(isempty(lines{end}), 'CSV does not end with a newline');
lines = lines(1:end - 1);
want = 't,q,q_ref,theta,J_hat,b_hat,error,q_dot,theta_dot,filtered_error,elastic_torque,desired_torque,motor_torque';
fxt_true(strcmp(lines{1}, want), 'CSV header is\n  %s\nexpected\n  %s', lines{1}, want);
fxt_true(numel(lines) == numel(res.trace.t) + 1, 'CSV has %d data rows, trace %d samples', numel(lines) - 1, numel(res.trace.t));
names = strsplit(lines{1}, ',');
M = zeros(numel(lines) - 1, numel(names));
for i = 2:numel(lines)
    M(i - 1, :) = str2double(strsplit(lines{i}, ','));
end
for j = 1:numel(names)
    got = M(:, j);
    want_col = res.trace.(names{j});
    bad = find(got ~= want_col, 1);
    fxt_true(isempty(bad), 'CSV column %s row %d reads back as %.17g, written %.17g (not round-trip)', ...
        names{j}, bad, got(max([bad, 1])), want_col(max([bad, 1])));
end
left = dir(fullfile(d, '.*tmp'));
fxt_true(isempty(left), 'temporary file left: %s', strjoin({left.name}, ', '));

% Only the seed columns, or seed plus a chosen extra (seed always first).
flexarm_write_csv(res, file, 'seed');
fid = fopen(file, 'r'); h = fgetl(fid); fclose(fid);
fxt_true(strcmp(h, 't,q,q_ref,theta,J_hat,b_hat,error'), 'seed-only header is %s', h);
flexarm_write_csv(res, file, {'motor_torque', 'q'});
fid = fopen(file, 'r'); h = fgetl(fid); fclose(fid);
fxt_true(strcmp(h, 't,q,q_ref,theta,J_hat,b_hat,error,motor_torque'), 'seed+extra header is %s', h);
rmdir(d, 's');
end
