function text = flexarm_write_summary(summary, path)
%FLEXARM_WRITE_SUMMARY  Write summary.json, atomically.
%   FLEXARM_WRITE_SUMMARY(SUMMARY, PATH) writes the summary struct of
%   FLEXARM_SIMULATE (or a whole result, whose .summary is taken) as a JSON object with
%   the keys of spec/SEMANTICS.md in this order: status, reason, stop_time, steps,
%   rms_error, max_abs_error, J_hat_final, b_hat_final, q_final, q_dot_final,
%   theta_final, theta_dot_final. Numbers are written so that they read back as the
%   same doubles; a non-finite number is written as null. The file is written to a
%   temporary file in the same folder, then renamed.
%   TEXT = FLEXARM_WRITE_SUMMARY(SUMMARY) returns the JSON text without writing.

if isfield(summary, 'summary')
    summary = summary.summary;
end
keys = {'status', 'reason', 'stop_time', 'steps', 'rms_error', 'max_abs_error', ...
    'J_hat_final', 'b_hat_final', 'q_final', 'q_dot_final', 'theta_final', 'theta_dot_final'};
lines = cell(1, numel(keys));
for i = 1:numel(keys)
    v = summary.(keys{i});
    if ischar(v)
        if isempty(v)
            s = '""';
        else
            s = jsonencode(v);
        end
    elseif strcmp(keys{i}, 'steps')
        s = sprintf('%d', round(v));
    elseif ~isfinite(v)
        s = 'null';
    else
        s = sprintf('%.15g', v);
        if str2double(s) ~= v
            s = sprintf('%.16g', v);
        end
        if str2double(s) ~= v
            s = sprintf('%.17g', v);
        end
        if isempty(regexp(s, '[.eE]', 'once'))
            s = [s '.0'];
        end
    end
    lines{i} = sprintf('  "%s": %s', keys{i}, s);
end
text = sprintf('{\n%s\n}\n', strjoin(lines, sprintf(',\n')));
if nargin < 2
    return;
end
flexarm_atomic_write(path, text);
if nargout == 0
    clear text;
end
end
