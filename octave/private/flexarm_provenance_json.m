function text = flexarm_provenance_json(scenario, set_texts, argv)
%FLEXARM_PROVENANCE_JSON  summary.json's provenance object, as JSON text indented for a member of
%   the summary (internal; spec/CLI.md, "Publishing output"): SCENARIO as given ('' for none:
%   benchmark), the --set texts as given, the tool, its version, the commit the wrapper found
%   (FLEXARM_COMMIT, else null), the command line
%   ARGV (the arguments after the tool's name) with the tool's name first.
tool = 'flexarm-octave';
if isempty(scenario)
    scenario = 'benchmark';
end
command = [{tool}, argv(:)'];
text = sprintf(['{\n    "scenario": %s,\n    "overrides": %s,\n    "tool": %s,\n    "implementation": "octave",\n' ...
    '    "version": %s,\n    "commit": %s,\n    "command": %s\n  }'], ...
    str(scenario), list(set_texts), str(tool), str(flexarm_version()), commit_json(), list(command));
end

function s = str(v)
s = flexarm_json_scalar(v);
end

function s = list(c)
if isempty(c)
    s = '[]';
    return;
end
parts = cellfun(@str, c, 'UniformOutput', false);
s = sprintf('[\n%s\n    ]', strjoin(cellfun(@(x) ['      ' x], parts, 'UniformOutput', false), sprintf(',\n')));
end

function s = commit_json()
c = getenv('FLEXARM_COMMIT');
if ~isempty(regexp(c, '^[0-9a-f]{40}$', 'once'))
    s = ['"' c '"'];
else
    s = 'null';
end
end
