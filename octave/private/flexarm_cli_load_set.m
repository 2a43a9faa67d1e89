function sc = flexarm_cli_load_set(names, sets)
%FLEXARM_CLI_LOAD_SET  The validated scenario NAMES ({} or {SCENARIO}) names, with the --set
%   pairs SETS (rows {KEY, VALUE}) applied in order, as a run reads it (internal).
sc = flexarm_cli_load(names);
for k = 1:size(sets, 1)
    sc = flexarm_set(sc, sets{k, 1}, sets{k, 2});
end
sc = flexarm_validate(sc);
end
