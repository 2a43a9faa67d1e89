function flexarm_publish(outdir, write_fn, wrapper_pid)
%FLEXARM_PUBLISH  Write a run's files into a new temporary folder, then swap it in (spec/CLI.md) (internal).
%   OUTDIR is absolute. WRITE_FN(TMP) writes every file into the folder TMP, created
%   exclusively beside OUTDIR as .NAME.tmp-<pid>-<random> (after the folders that runs
%   killed by SIGKILL left there are removed: FLEXARM_REMOVE_LEFTOVERS). Then OUTDIR (if any) is renamed
%   aside, TMP renamed to OUTDIR and the old folder removed: a reader sees the old
%   outputs or the new ones, never a mix. On any error, and on an interrupt, the
%   temporary folder is removed and nothing is published. WRAPPER_PID (when not
%   empty) is the process of the octave/flexarm wrapper: when it is gone (killed),
%   nothing is published.
[parent, name, ext] = fileparts(outdir);
name = [name ext];
if exist(parent, 'dir') ~= 7
    [ok, msg] = mkdir(parent);
    if ~ok
        error('flexarm:io', 'cannot create %s: %s', parent, msg);
    end
end
flexarm_remove_leftovers(parent, name);
tag = flexarm_random_tag();
asides = cell(1, 4);
for i = 1:numel(asides)
    asides{i} = fullfile(parent, sprintf('.%s.old-%s-%d', name, tag, i));
end
tmp = '';
for attempt = 1:10
    cand = fullfile(parent, sprintf('.%s.tmp-%s', name, flexarm_random_tag()));
    if flexarm_path_exists(cand)
        continue;
    end
    [ok, msg] = mkdir(cand);
    if ok && isempty(msg)   % mkdir reports an existing folder as success with a message
        tmp = cand;
        break;
    end
end
if isempty(tmp)
    error('flexarm:io', 'cannot create a temporary folder in %s', parent);
end
cleanup = onCleanup(@() flexarm_publish_cleanup(tmp, asides, outdir));
write_fn(tmp);
flexarm_check_wrapper(wrapper_pid);
for i = 1:numel(asides)
    if flexarm_path_exists(outdir)
        [err, msg] = flexarm_rename_status(outdir, asides{i});
        if err ~= 0 && flexarm_path_exists(outdir)
            error('flexarm:io', 'cannot move the old %s aside: %s', outdir, msg);
        end
    end
    [err, msg] = flexarm_rename_status(tmp, outdir);
    if err == 0
        return;   % CLEANUP removes the old outputs
    end
    % Another run published OUTDIR between the two renames: move that one aside too.
end
error('flexarm:io', 'cannot rename %s to %s: %s', tmp, outdir, msg);
end
