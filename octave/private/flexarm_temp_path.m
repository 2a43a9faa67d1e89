function tmp = flexarm_temp_path(path)
%FLEXARM_TEMP_PATH  A fresh hidden file name in the folder of PATH (internal).
[folder, name, ext] = fileparts(path);
if isempty(folder)
    folder = '.';
end
[~, base] = fileparts(tempname());
tmp = fullfile(folder, ['.' name ext '.' base '.tmp']);
end
