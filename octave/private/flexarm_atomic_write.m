function flexarm_atomic_write(path, text)
%FLEXARM_ATOMIC_WRITE  Write TEXT to a temporary file beside PATH, then rename it to PATH.
%   A failed write removes the temporary file and leaves PATH as it was.
tmp = flexarm_temp_path(path);
fid = fopen(tmp, 'w');
if fid < 0
    error('flexarm:io', 'cannot write %s', tmp);
end
try
    fprintf(fid, '%s', text);
    if fclose(fid) ~= 0
        error('flexarm:io', 'cannot write %s', tmp);
    end
catch err
    if any(fopen('all') == fid)
        fclose(fid);
    end
    if exist(tmp, 'file')
        delete(tmp);
    end
    rethrow(err);
end
flexarm_rename(tmp, path);
end
