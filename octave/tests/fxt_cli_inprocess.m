function [rc, text] = fxt_cli_inprocess(args)
%FXT_CLI_INPROCESS  Run flexarm_cli(ARGS{:}) in this process; RC its exit status and
%   TEXT what it printed on standard output (standard error is not captured).
text = evalc('rc = flexarm_cli(args{:});');
end
