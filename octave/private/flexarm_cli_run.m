function rc = flexarm_cli_run(args)
%FLEXARM_CLI_RUN  Body of FLEXARM_CLI: parse ARGS, run, write; errors go up (internal).
rc = 0;
if isempty(args) || any(strcmp(args{1}, {'help', '-h', '--help'}))
    if isempty(args)
        fprintf(2, '%s', flexarm_cli_usage());
        rc = 1;
    else
        fprintf('%s', flexarm_cli_usage());
    end
    return;
end
if ~strcmp(args{1}, 'run')
    error('flexarm:usage', 'unknown command ''%s'' (expected ''run'')', args{1});
end

scenario_file = '';
sets = cell(0, 2);
outdir = '';
backend = 'auto';
do_plot = false;
i = 2;
while i <= numel(args)
    a = args{i};
    [opt, val, has_val] = flexarm_split_option(a);
    switch opt
        case {'--set', '--out', '--backend'}
            if ~has_val
                if i == numel(args)
                    if strcmp(opt, '--set')
                        error('flexarm:invalid', '--set: needs KEY=VALUE, e.g. --set plant.stiffness=10');
                    end
                    error('flexarm:usage', '%s needs a value', opt);
                end
                i = i + 1;
                val = args{i};
            end
            switch opt
                case '--set'
                    eq = find(val == '=', 1);
                    if isempty(eq) || eq == 1
                        error('flexarm:invalid', '%s: --set needs KEY=VALUE, e.g. --set plant.stiffness=10', val);
                    end
                    sets(end + 1, :) = {val(1:eq - 1), val(eq + 1:end)}; %#ok<AGROW>
                case '--out'
                    outdir = val;
                case '--backend'
                    backend = lower(val);
                    if ~any(strcmp(backend, {'auto', 'oct', 'mex', 'm'}))
                        error('flexarm:usage', 'unknown backend ''%s'' (auto, oct, mex or m)', val);
                    end
            end
        case '--plot'
            do_plot = true;
        case {'-h', '--help'}
            fprintf('%s', flexarm_cli_usage());
            return;
        otherwise
            if numel(a) >= 1 && a(1) == '-'
                error('flexarm:usage', 'unknown option ''%s''', a);
            end
            if ~isempty(scenario_file)
                error('flexarm:usage', 'more than one scenario given (''%s'', ''%s'')', scenario_file, a);
            end
            scenario_file = a;
    end
    i = i + 1;
end

% Scenario: file or embedded benchmark, overrides, validation. Nothing written before.
if isempty(scenario_file)
    here = fileparts(fileparts(mfilename('fullpath')));   % the toolbox, above private/
    bench = fullfile(here, '..', 'spec', 'scenarios', 'json', 'benchmark.json');
    if exist(bench, 'file') == 2
        sc = flexarm_load_scenario(bench);
    else
        sc = flexarm_default_scenario();
    end
else
    sc = flexarm_load_scenario(scenario_file);
end
for k = 1:size(sets, 1)
    sc = flexarm_set(sc, sets{k, 1}, sets{k, 2});
end
sc = flexarm_validate(sc);

% Run.
t0 = tic;
res = flexarm_simulate(sc, 'backend', backend);
elapsed = toc(t0);

% Write.
if isempty(outdir)
    outdir = fullfile('out', sc.name);
end
if exist(outdir, 'dir') ~= 7
    [ok, msg] = mkdir(outdir);
    if ~ok
        error('flexarm:io', 'cannot create %s: %s', outdir, msg);
    end
end
csv_path = fullfile(outdir, 'trace.csv');
json_path = fullfile(outdir, 'summary.json');
flexarm_write_csv(res, csv_path);
flexarm_write_summary(res.summary, json_path);

s = res.summary;
if strcmp(s.status, 'ok')
    fprintf('%s: ok, %d steps to t = %.15g s (backend %s, %.3f s)\n', sc.name, s.steps, s.stop_time, res.backend, elapsed);
else
    rc = 3;
    fprintf('%s: %s at t = %.15g s (%s); trace ends after %d steps (backend %s)\n', ...
        sc.name, s.status, s.stop_time, s.reason, s.steps, res.backend);
end
fprintf('  rms error %.6g rad, max |error| %.6g rad\n', s.rms_error, s.max_abs_error);
fprintf('  J_hat %.6g (true %.6g), b_hat %.6g (true %.6g)\n', s.J_hat_final, sc.plant.link_inertia, ...
    s.b_hat_final, sc.plant.link_damping);
fprintf('  wrote %s and %s\n', csv_path, json_path);
if do_plot
    files = flexarm_plot(res, outdir);
    fprintf('  plots %s\n', strjoin(files, ', '));
end
end
