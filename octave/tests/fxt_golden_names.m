function names = fxt_golden_names()
%FXT_GOLDEN_NAMES  Names of every spec/golden/*.json, sorted.
p = fxt_paths();
files = dir(fullfile(p.golden, '*.json'));
names = sort(cellfun(@(f) f(1:end - 5), {files.name}, 'UniformOutput', false));
if isempty(names)
    error('flexarm:test', 'no golden files in %s', p.golden);
end
end
