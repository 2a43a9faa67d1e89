function flexarm_cli_write(tmp, res, do_plot, sc, provenance)
%FLEXARM_CLI_WRITE  Write trace.csv, summary.json with its PROVENANCE member (the JSON text of
%   FLEXARM_PROVENANCE_JSON), the resolved scenario SC as scenario.toml and scenario.json (and the
%   PNGs) of RES into the folder TMP (internal).
flexarm_write_csv(res, fullfile(tmp, 'trace.csv'), flexarm_cli_columns());
summary = flexarm_write_summary(res.summary);
summary = sprintf('%s,\n  "provenance": %s\n}\n', regexprep(summary, '\n}\n$', ''), provenance);
flexarm_atomic_write(fullfile(tmp, 'summary.json'), summary);
flexarm_atomic_write(fullfile(tmp, 'scenario.toml'), flexarm_scenario_toml(sc));
flexarm_atomic_write(fullfile(tmp, 'scenario.json'), flexarm_scenario_json(sc));
if do_plot
    files = flexarm_plot(res, tmp);
    for i = 1:numel(files)
        flexarm_check_png(files{i});
    end
end
end
