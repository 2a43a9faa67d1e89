function text = fxt_json_default(v)
%FXT_JSON_DEFAULT  JSON (and TOML) text of a schema default: a number, a string or a list of numbers.
if ischar(v)
    text = ['"' v '"'];
elseif isempty(v)
    text = '[]';
elseif isscalar(v)
    text = sprintf('%.17g', v);
else
    parts = arrayfun(@(x) sprintf('%.17g', x), v(:)', 'UniformOutput', false);
    text = ['[' strjoin(parts, ', ') ']'];
end
end
