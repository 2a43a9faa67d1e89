function note = test_cli_publish()
%TEST_CLI_PUBLISH  Publishing by spec/CLI.md: DIR must be new or hold only flexarm outputs
%   (else exit 2 before the run, DIR untouched); a new run replaces the whole old folder;
%   no temporary folder is left; concurrent runs into one DIR leave one whole run; a folder
%   a run killed by SIGKILL left is removed by the next run (and nothing else); on a
%   full disk (a 64 KiB tmpfs) the run exits 1, prints no "wrote", publishes nothing and
%   leaves the old outputs as they were.
note = '';
d = fxt_tempdir('publish');
old = pwd();
back = onCleanup(@() cd(old));
cd(d);
short = {'--set', 'sim.t_final=0.05'};

% Foreign content, a file, a link: refused before the run, nothing changed.
mkdir('foreign');
fxt_write(fullfile('foreign', 'notes.txt'), 'mine');
mkdir(fullfile('withdir'));
mkdir(fullfile('withdir', 'sub'));
fxt_write('plainfile', 'x');
cases = {'foreign', 'notes.txt'; 'withdir', 'sub'; 'plainfile', 'is not a folder'};
if system('ln -s foreign link') == 0
    cases(end + 1, :) = {'link', 'symbolic link'};
end
for i = 1:size(cases, 1)
    [rc, text] = fxt_wrapper_text(d, sprintf('run --set sim.t_final=0.05 --out %s', cases{i, 1}));
    fxt_true(rc == 2 && ~isempty(strfind(text, cases{i, 1})) && ~isempty(strfind(text, cases{i, 2})), ...
        '--out %s: rc %d, expected 2 naming it:\n%s', cases{i, 1}, rc, text);
end
fxt_true(strcmp(fileread(fullfile('foreign', 'notes.txt')), 'mine'), 'the foreign file changed');
fxt_true(numel(dir('foreign')) == 3, 'something was written into the foreign folder');

% A new run replaces the old folder as a whole; default DIR is out/<name>, with --set
% out/<name>-<first 8 hex digits of the SHA-256 of the --set texts joined by a line feed>.
[rc, text] = fxt_cli_inprocess([{'run', '--out', 'o'}, short]);
fxt_true(rc == 0, 'first run: rc %d (%s)', rc, text);
fxt_write(fullfile('o', 'old_plot.png'), 'old');
[rc, text] = fxt_cli_inprocess({'run', '--out', 'o', '--set', 'sim.t_final=0.1'});
fxt_true(rc == 0, 'second run: rc %d (%s)', rc, text);
s = jsondecode(fileread(fullfile('o', 'summary.json')));
fxt_true(s.steps == 200, 'second run did not replace the summary (steps %d)', s.steps);
names = dir('o');
names = sort(setdiff({names.name}, {'.', '..'}));
fxt_true(isequal(names, {'summary.json', 'trace.csv'}), 'after the swap o holds %s', strjoin(names, ', '));
[rc, text] = fxt_cli_inprocess([{'run', '--set', 'name=my_run'}, short]);
% SHA-256 of "name=my_run\nsim.t_final=0.05" starts 6c949e77
fxt_true(rc == 0 && exist(fullfile('out', 'my_run-6c949e77', 'summary.json'), 'file') == 2, ...
    'default DIR out/my_run-6c949e77: rc %d (%s)', rc, text);
fxt_no_leftovers(d, 'after the runs');

% Concurrent runs into one DIR: one whole run is left.
p = fxt_paths();
cmd = '';
for k = 1:3
    cmd = sprintf('%s ''%s'' run --set sim.t_final=%g --out c > /dev/null 2>&1 & ', cmd, p.wrapper, 0.05 * k);
end
[st, text] = system(sprintf('cd ''%s'' && { %s wait; }', d, cmd));
fxt_true(st == 0, 'concurrent runs: %s', text);
s = jsondecode(fileread(fullfile('c', 'summary.json')));
rows = numel(strsplit(strtrim(fileread(fullfile('c', 'trace.csv'))), sprintf('\n'))) - 1;
fxt_true(rows == s.steps + 1 && any(s.steps == [100, 200, 300]), 'concurrent runs left a mix: %d rows, steps %d', rows, s.steps);
fxt_no_leftovers(d, 'after concurrent runs');

% A folder that a run killed by SIGKILL left (its process gone) is removed by the next run
% into DIR; a live run's folder, a link, another pattern and a folder holding more are not.
[~, out] = system('sh -c ''echo $$''');
dead = strtrim(out);
live = sprintf('%d', getpid());
gone = {['.k.tmp-' dead '-0a1b'], ['.k.old-' dead '-x_y-1']};
kept = {['.k.tmp-' live '-0a1b'], ['.k.tmp-' dead], ['.k.tmp-' dead '-notes']};
for n = [gone, kept]
    mkdir(n{1});
    fxt_write(fullfile(n{1}, 'trace.csv'), 'old');
end
fxt_write(fullfile(['.k.tmp-' dead '-notes'], 'notes.txt'), 'mine');
[rc, text] = fxt_cli_inprocess([{'run', '--out', 'k'}, short]);
fxt_true(rc == 0 && exist(fullfile('k', 'summary.json'), 'file') == 2, 'run after a killed one: rc %d (%s)', rc, text);
for n = gone
    fxt_true(exist(n{1}, 'dir') ~= 7, 'the killed run''s %s is still there', n{1});
end
for n = kept
    fxt_true(exist(n{1}, 'dir') == 7, '%s was removed', n{1});
    [~, ~] = rmdir(n{1}, 's');
end
cd(old);
rmdir(d, 's');

% Full disk.
if ispc() || system('command -v mount >/dev/null 2>&1') ~= 0
    note = 'disk-full part skipped: no mount command';
    return;
end
m = fxt_tempdir('tmpfs');
[st, text] = system(sprintf('mount -t tmpfs -o size=64k tmpfs ''%s'' 2>&1', m));
if st ~= 0
    rmdir(m);
    note = ['disk-full part skipped: mounting a tmpfs is not permitted (' strtrim(text) ')'];
    return;
end
unmount = onCleanup(@() system(sprintf('umount ''%s'' && rmdir ''%s''', m, m)));
out = fullfile(m, 'o');
[rc, text] = fxt_wrapper_text(m, sprintf('run --set sim.t_final=1 --out ''%s''', out));
fxt_true(rc == 1, 'full disk, new DIR: rc %d, expected 1:\n%s', rc, text);
fxt_true(isempty(strfind(text, 'wrote')), 'full disk: it says it wrote:\n%s', text);
fxt_true(~isempty(strfind(text, 'disk full')) || ~isempty(strfind(text, 'cannot write')), 'full disk: no message:\n%s', text);
fxt_no_leftovers(m, 'full disk, new DIR', {});
[rc, text] = fxt_wrapper_text(m, sprintf('run --set sim.t_final=0.005 --out ''%s''', out));
fxt_true(rc == 0, 'small run on the tmpfs: rc %d:\n%s', rc, text);
before = {fileread(fullfile(out, 'trace.csv')), fileread(fullfile(out, 'summary.json'))};
[rc, text] = fxt_wrapper_text(m, sprintf('run --set sim.t_final=1 --out ''%s''', out));
fxt_true(rc == 1 && isempty(strfind(text, 'wrote')), 'full disk, old DIR: rc %d:\n%s', rc, text);
after = {fileread(fullfile(out, 'trace.csv')), fileread(fullfile(out, 'summary.json'))};
fxt_true(isequal(before, after), 'full disk: the old outputs changed');
fxt_no_leftovers(m, 'full disk, old DIR', {'o'});
end
