function rc = flexarm_cli_run(args)
%FLEXARM_CLI_RUN  Body of FLEXARM_CLI: the command, then its options; errors go up (internal).
if isempty(args)
    error('flexarm:usage', 'no command given');
end
for i = 1:numel(args)
    if ~ischar(args{i})
        error('flexarm:usage', 'every argument must be text');
    end
end
switch args{1}
    case {'--help', '-h'}
        fprintf('%s', flexarm_cli_usage());
        rc = 0;
    case 'run'
        rc = flexarm_cli_cmd_run(args(2:end));
    case 'scenario'
        rc = flexarm_cli_cmd_scenario(args(2:end));
    otherwise
        if ~isempty(args{1}) && args{1}(1) == '-'
            error('flexarm:usage', 'unknown option ''%s'' before the command (run or scenario)', args{1});
        end
        error('flexarm:usage', 'unknown command ''%s''%s (run, scenario or --help)', args{1}, ...
            flexarm_did_you_mean(args{1}, {'run', 'scenario'}));
end
end
