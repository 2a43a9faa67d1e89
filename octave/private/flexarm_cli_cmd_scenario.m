function rc = flexarm_cli_cmd_scenario(args)
%FLEXARM_CLI_CMD_SCENARIO  'scenario list', 'scenario show [SCENARIO]', 'scenario validate SCENARIO ...' (internal).
%   show and validate take --set KEY=VALUE (repeatable). validate takes several SCENARIOs:
%   one line each on stdout, 'SCENARIO: valid' or 'SCENARIO: invalid: KEY: RULE', and RC 2
%   if any is invalid (spec/CLI.md); with one SCENARIO the error goes up as usual.
rc = 0;
if any(strcmp(args, '--help')) || any(strcmp(args, '-h'))
    fprintf('%s', flexarm_cli_usage());
    return;
end
if isempty(args)
    error('flexarm:usage', 'scenario needs list, show or validate');
end
rest = {};
sets = cell(0, 2);
i = 2;
while i <= numel(args)
    a = args{i};
    [opt, val, has_val] = flexarm_split_option(a);
    if strcmp(opt, '--set') && ~strcmp(args{1}, 'list')
        if ~has_val
            if i == numel(args)
                error('flexarm:usage', '--set needs a value');
            end
            i = i + 1;
            val = args{i};
        end
        eq = find(val == '=', 1);
        if isempty(eq)
            error('flexarm:usage', '--set needs KEY=VALUE, e.g. --set plant.stiffness=10 (got ''%s'')', val);
        end
        if isempty(strtrim(val(1:eq - 1)))
            error('flexarm:usage', '--set needs a KEY before ''='' (got ''%s'')', val);
        end
        sets(end + 1, :) = {val(1:eq - 1), val(eq + 1:end)}; %#ok<AGROW>
    elseif ~isempty(a) && a(1) == '-'
        error('flexarm:usage', 'unknown option ''%s'' for scenario %s', a, args{1});
    else
        rest{end + 1} = a; %#ok<AGROW>
    end
    i = i + 1;
end
switch args{1}
    case 'list'
        if ~isempty(rest)
            error('flexarm:usage', 'scenario list takes no argument (got ''%s'')', rest{1});
        end
        names = flexarm_builtin_scenarios();
        fprintf('%s\n', names{:});
    case 'show'
        if numel(rest) > 1
            error('flexarm:usage', 'scenario show takes one SCENARIO (got ''%s'' and ''%s'')', rest{1}, rest{2});
        end
        sc = flexarm_cli_load_set(rest, sets);
        fprintf('%s', flexarm_scenario_json(sc));
    case 'validate'
        if isempty(rest)
            error('flexarm:usage', 'scenario validate needs SCENARIO');
        end
        if numel(rest) == 1
            flexarm_cli_load_set(rest, sets);
            fprintf('%s: valid\n', rest{1});
            return;
        end
        for k = 1:numel(rest)
            try
                flexarm_cli_load_set(rest(k), sets);
                line = [rest{k} ': valid'];
            catch err
                if ~strcmp(err.identifier, 'flexarm:invalid')
                    rethrow(err);
                end
                line = [rest{k} ': invalid: ' strtrim(err.message)];
                rc = 2;
            end
            line(line == sprintf('\n') | line == sprintf('\r')) = ' ';
            fprintf('%s\n', line);
        end
    otherwise
        error('flexarm:usage', 'unknown scenario command ''%s''%s (list, show or validate)', args{1}, ...
            flexarm_did_you_mean(args{1}, {'list', 'show', 'validate'}));
end
end
