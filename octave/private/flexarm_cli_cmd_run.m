function rc = flexarm_cli_cmd_run(args)
%FLEXARM_CLI_CMD_RUN  'run [SCENARIO] [--set KEY=VALUE ...] [--out DIR] ...' (internal).
rc = 0;
scenario = {};
sets = cell(0, 2);
set_texts = {};   % each --set text as given: the default DIR's hash
outdir = '';
backend = 'auto';
do_plot = false;
i = 1;
while i <= numel(args)
    a = args{i};
    [opt, val, has_val] = flexarm_split_option(a);
    switch opt
        case {'--set', '--out', '--backend'}
            if ~has_val
                if i == numel(args)
                    error('flexarm:usage', '%s needs a value', opt);
                end
                i = i + 1;
                val = args{i};
            end
            switch opt
                case '--set'
                    eq = find(val == '=', 1);
                    if isempty(eq)
                        error('flexarm:usage', '--set needs KEY=VALUE, e.g. --set plant.stiffness=10 (got ''%s'')', val);
                    end
                    if isempty(strtrim(val(1:eq - 1)))
                        error('flexarm:usage', '--set needs a KEY before ''='' (got ''%s'')', val);
                    end
                    sets(end + 1, :) = {val(1:eq - 1), val(eq + 1:end)}; %#ok<AGROW>
                    set_texts{end + 1} = val; %#ok<AGROW>
                case '--out'
                    if isempty(val)
                        error('flexarm:usage', '--out needs a folder');
                    end
                    outdir = val;
                case '--backend'
                    backend = lower(val);
                    if ~any(strcmp(backend, {'auto', 'oct', 'mex', 'm'}))
                        error('flexarm:usage', 'unknown backend ''%s'' (auto, oct, mex or m)', val);
                    end
            end
        case '--plot'
            do_plot = true;
        case '--no-plots'
            do_plot = false;
        case {'-h', '--help'}
            fprintf('%s', flexarm_cli_usage());
            return;
        otherwise
            if ~isempty(a) && a(1) == '-'
                error('flexarm:usage', 'unknown option ''%s''', a);
            end
            if ~isempty(scenario)
                error('flexarm:usage', 'more than one SCENARIO given (''%s'', ''%s'')', scenario{1}, a);
            end
            scenario = {a};
    end
    i = i + 1;
end

% Scenario, overrides, validation, output folder: nothing is written before.
sc = flexarm_cli_load(scenario);
for k = 1:size(sets, 1)
    sc = flexarm_set(sc, sets{k, 1}, sets{k, 2});
end
sc = flexarm_validate(sc);
if isempty(outdir)
    outdir = flexarm_default_outdir(sc.name, set_texts);
end
target = flexarm_abs_path(outdir);
flexarm_check_outdir(target, outdir);
wrapper_pid = str2double(getenv('FLEXARM_WRAPPER_PID'));
if ~(isfinite(wrapper_pid) && wrapper_pid > 0)
    wrapper_pid = [];
end

t0 = tic;
res = flexarm_simulate(sc, 'backend', backend);
elapsed = toc(t0);
% What ran (spec/CLI.md): the resolved scenario and summary.json's provenance, beside the trace.
provenance = flexarm_provenance_json(strjoin(scenario, ''), set_texts, [{'run'}, args(:)']);
flexarm_publish(target, @(tmp) flexarm_cli_write(tmp, res, do_plot, sc, provenance), wrapper_pid);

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
if do_plot
    fprintf('  wrote %s: trace.csv, summary.json, scenario.toml, scenario.json and the plots\n', outdir);
else
    fprintf('  wrote %s: trace.csv, summary.json, scenario.toml and scenario.json\n', outdir);
end
end
