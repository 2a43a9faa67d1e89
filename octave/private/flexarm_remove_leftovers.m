function removed = flexarm_remove_leftovers(parent, name)
%FLEXARM_REMOVE_LEFTOVERS  Remove what runs killed by SIGKILL left beside PARENT/NAME (internal).
%   The rule of spec/CLI.md, "Publishing output": each entry of PARENT named exactly
%   .NAME.tmp-PID-RANDOM or .NAME.old-PID-RANDOM (RANDOM: letters, digits, - and _) that is
%   a folder (not a link), owned by this user, holding only flexarm's outputs (regular
%   files named as FLEXARM_IS_OUTPUT says), and whose PID is no running process, is removed
%   with those files. Links are never followed; anything else is left alone; failures are
%   ignored. REMOVED lists the names removed.
removed = {};
if ~exist('OCTAVE_VERSION', 'builtin')
    return;
end
[names, err] = readdir(parent);
if err ~= 0
    return;
end
prefix = ['.' name];
for i = 1:numel(names)
    n = names{i};
    if numel(n) <= numel(prefix) || ~strncmp(n, prefix, numel(prefix))
        continue;
    end
    tok = regexp(n(numel(prefix) + 1:end), '^\.(?:tmp|old)-([0-9]{1,9})-[A-Za-z0-9_-]+$', 'tokens', 'once');
    if isempty(tok)
        continue;
    end
    pid = str2double(tok{1});
    if ~(pid > 0) || pid == getpid()
        continue;
    end
    [e, ~] = kill(pid, 0);
    if e == 0 || exist(sprintf('/proc/%d', pid), 'dir') == 7
        continue;   % a running process: a live run's folder
    end
    full = fullfile(parent, n);
    [info, e] = lstat(full);
    if e ~= 0 || ~S_ISDIR(info.mode) || S_ISLNK(info.mode) || info.uid ~= geteuid()
        continue;
    end
    [inside, e] = readdir(full);
    if e ~= 0
        continue;
    end
    inside = inside(~strcmp(inside, '.') & ~strcmp(inside, '..'));
    ok = true;
    for k = 1:numel(inside)
        [fi, e] = lstat(fullfile(full, inside{k}));
        m = inside{k};
        output = flexarm_is_output(m);
        if e ~= 0 || ~S_ISREG(fi.mode) || ~output
            ok = false;
            break;
        end
    end
    if ~ok
        continue;
    end
    for k = 1:numel(inside)
        unlink(fullfile(full, inside{k}));
    end
    if rmdir(full)
        removed{end + 1} = n; %#ok<AGROW>
    end
end
end
