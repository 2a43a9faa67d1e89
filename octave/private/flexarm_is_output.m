function ok = flexarm_is_output(name)
%FLEXARM_IS_OUTPUT  Whether NAME is one of flexarm's outputs (spec/CLI.md) (internal).
%   The files of a run folder that every flexarm tool treats as its own, whether or not it
%   writes them: trace.csv, trace.parquet, summary.json, scenario.toml, scenario.json,
%   report.html, analysis.json, analysis.txt and *.png.
ok = any(strcmp(name, {'trace.csv', 'trace.parquet', 'summary.json', 'scenario.toml', 'scenario.json', ...
    'report.html', 'analysis.json', 'analysis.txt'})) || (numel(name) > 4 && strcmp(name(end - 3:end), '.png'));
end
