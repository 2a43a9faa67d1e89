function flexarm_check_outdir(outdir, shown)
%FLEXARM_CHECK_OUTDIR  Refuse an output folder that is not flexarm's (spec/CLI.md) (internal).
%   OUTDIR (absolute) may be absent, or a real folder (not a link) holding only flexarm's
%   outputs (FLEXARM_IS_OUTPUT). SHOWN is the name to print.
if strcmp(outdir, '/')
    flexarm_invalid(shown, 'must name a folder below /');
end
if ~flexarm_path_exists(outdir)
    return;
end
if exist('OCTAVE_VERSION', 'builtin')
    info = lstat(outdir);
    if S_ISLNK(info.mode)
        flexarm_invalid(shown, 'is a symbolic link; give the folder itself with --out');
    end
end
if exist(outdir, 'dir') ~= 7
    flexarm_invalid(shown, 'exists and is not a folder; give a new or flexarm''s own folder with --out');
end
d = dir(outdir);
for i = 1:numel(d)
    n = d(i).name;
    if any(strcmp(n, {'.', '..'}))
        continue;
    end
    ok = ~d(i).isdir && flexarm_is_output(n);
    if ~ok
        flexarm_invalid(shown, sprintf(['holds ''%s'', which is not a flexarm output (only flexarm''s run files ' ...
            'may be there: trace.csv, summary.json, *.png, scenario.toml, report.html, ...); give a new or empty ' ...
            'folder with --out'], n));
    end
end
end
