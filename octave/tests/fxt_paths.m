function p = fxt_paths()
%FXT_PATHS  Folders the tests use: toolbox (octave/), repository root, spec/.
p = struct();
p.tests = fileparts(mfilename('fullpath'));
p.toolbox = fileparts(p.tests);
p.root = fileparts(p.toolbox);
p.spec = fullfile(p.root, 'spec');
p.golden = fullfile(p.spec, 'golden');
p.scenarios = fullfile(p.spec, 'scenarios', 'json');
p.wrapper = fullfile(p.toolbox, 'flexarm');
end
