function rc = flexarm_cli(varargin)
%FLEXARM_CLI  The command line of spec/CLI.md; returns the exit status.
%   RC = FLEXARM_CLI('run', [SCENARIO], '--set', 'KEY=VALUE', ..., '--out', DIR, ...
%                    '--backend', 'auto'|'oct'|'mex'|'m', '--plot', '--no-plots')
%   RC = FLEXARM_CLI('scenario', 'list' | 'show' [SCENARIO] | 'validate' SCENARIO ..., '--set', 'KEY=VALUE', ...)
%   RC = FLEXARM_CLI('--help')
%   SCENARIO is a .json file or the name of a built-in scenario (spec/scenarios/json);
%   none means benchmark. Each --set overrides one key (KEY=VALUE, the value read as a
%   TOML value) before validation. A run writes DIR/trace.csv and DIR/summary.json
%   (default DIR: out/<scenario name>, with --set out/<scenario name>-<first 8 hex digits of
%   the SHA-256 of the --set texts joined by line feeds>; --plot adds the PNGs) into a new temporary folder
%   beside DIR, then swaps it in; DIR must be absent or hold only flexarm outputs.
%   RC: 0 ok; 1 environment failure (a write failed; nothing published); 2 invalid
%   input or usage (one line on stderr; nothing written); 3 run stopped (diverged or
%   safety limit; trace and summary published).
%   The shell wrapper octave/flexarm calls exit(flexarm_cli(...)).

rc = 1;
try
    rc = flexarm_cli_run(varargin);
catch err
    msg = strtrim(strrep(err.message, sprintf('\n'), ' '));
    switch err.identifier
        case 'flexarm:invalid'
            fprintf(2, 'flexarm: %s\n', msg);
            rc = 2;
        case 'flexarm:usage'
            fprintf(2, 'flexarm: %s (see flexarm --help)\n', msg);
            rc = 2;
        otherwise
            fprintf(2, 'flexarm: error: %s\n', msg);
            rc = 1;
    end
end
end
