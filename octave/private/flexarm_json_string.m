function s = flexarm_json_string(ctx, i)
%FLEXARM_JSON_STRING  Decode the JSON string token I (internal): its escapes by jsondecode, which
%   also refuses a bad escape and half a surrogate pair ("\ud800"): a syntax error of the document.
t = ctx.tok{i};
if numel(t) < 2 || t(end) ~= '"'
    flexarm_json_syntax(ctx, i, 'unterminated string');
end
s = t(2:end - 1);
if any(s < 32)
    flexarm_json_syntax(ctx, i, 'control character in a string');
elseif any(s == '\')
    try
        s = jsondecode(t);
    catch err
        what = regexprep(err.message, '^jsondecode: parse error at offset \d+: |\.$', '');
        flexarm_json_syntax(ctx, i, [lower(what(1)) what(2:end)]);
    end
end
end
