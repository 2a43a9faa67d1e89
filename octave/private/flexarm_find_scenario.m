function path = flexarm_find_scenario(arg)
%FLEXARM_FIND_SCENARIO  The file a SCENARIO argument names (spec/CLI.md) (internal).
%   A file of that name wins; else a built-in name (benchmark, soft_joint, ...) gives
%   spec/scenarios/json/NAME.json; else the error 'ARG: no such file or built-in scenario'.
if flexarm_path_exists(arg)
    path = arg;
    return;
end
[names, folder] = flexarm_builtin_scenarios();
if any(strcmp(names, arg))
    path = fullfile(folder, [arg '.json']);
    return;
end
if isempty(names) || any(arg == '/') || any(arg == '\') || ~isempty(regexp(arg, '\.[A-Za-z]+$', 'once'))
    flexarm_invalid(arg, 'no such file');
end
flexarm_invalid(arg, ['no such file or built-in scenario' flexarm_did_you_mean(arg, names) ' (built-in: ' strjoin(names, ', ') ')']);
end
