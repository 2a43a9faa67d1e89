function note = test_cli_publish()
%TEST_CLI_PUBLISH  Publishing by spec/CLI.md, what the contract suite does not try: DIR that
%   holds a folder, or is a file or a link, is refused before the run (exit 2, untouched); the
%   default DIR of a run with --set carries the resolved name; of the folders a run killed by
%   SIGKILL left, the next run removes .tmp- and .old- ones and leaves names of another form.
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

% A run with --set names its default DIR out/<name>-<hash> after the resolved name (the hash and
% the whole replacement of a folder: the contract suite, test_a_run_with_set_writes_the_folder_...).
[rc, text] = fxt_cli_inprocess([{'run', '--set', 'name=my_run'}, short]);
% SHA-256 of "name=my_run\nsim.t_final=0.05" starts 6c949e77
fxt_true(rc == 0 && exist(fullfile('out', 'my_run-6c949e77', 'summary.json'), 'file') == 2, ...
    'default DIR out/my_run-6c949e77: rc %d (%s)', rc, text);
fxt_no_leftovers(d, 'after the runs');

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

% Concurrent runs into one DIR and a full disk: the contract suite (test_concurrent_runs_into_one_folder_
% leave_one_whole_run, test_a_full_disk_fails_and_publishes_nothing, test_a_write_over_the_file_size_limit_...).
end
