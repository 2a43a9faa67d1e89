function flexarm_rename(src, dst)
%FLEXARM_RENAME  Move SRC over DST in one step (same folder: an atomic rename) (internal).
if exist('OCTAVE_VERSION', 'builtin')
    [err, msg] = rename(src, dst);
    if err ~= 0
        error('flexarm:io', 'cannot rename %s to %s: %s', src, dst, msg);
    end
else
    [ok, msg] = movefile(src, dst, 'f');
    if ~ok
        error('flexarm:io', 'cannot rename %s to %s: %s', src, dst, msg);
    end
end
end
