function g = fxt_golden(name)
%FXT_GOLDEN  The golden vectors spec/golden/NAME.json and the scenario they are for.
%   G has fields of the JSON (summary, head, samples, tolerance, columns) and
%   scenario = the resolved spec/scenarios/json/NAME.json loaded by the toolbox.
p = fxt_paths();
g = jsondecode(fileread(fullfile(p.golden, [name '.json'])));
g.scenario_struct = flexarm_load_scenario(fullfile(p.scenarios, [name '.json']));
end
