function d = flexarm_default_outdir(name, set_texts)
%FLEXARM_DEFAULT_OUTDIR  The default DIR of a run (spec/CLI.md, "Publishing output") (internal).
%   out/NAME, or with --set out/NAME-HASH: HASH is the first 8 hex digits of the SHA-256 of the
%   --set texts as given (SET_TEXTS, a cell of char), joined by a line feed.
if isempty(set_texts)
    d = fullfile('out', name);
    return;
end
text = strjoin(set_texts, char(10));
if exist('OCTAVE_VERSION', 'builtin')
    digest = hash('sha256', text);
else   % MATLAB: the JVM's digest of the bytes
    md = java.security.MessageDigest.getInstance('SHA-256');
    bytes = typecast(md.digest(uint8(unicode2native(text, 'UTF-8'))), 'uint8');
    digest = lower(reshape(dec2hex(bytes, 2).', 1, []));
end
d = fullfile('out', [name '-' digest(1:8)]);
end
