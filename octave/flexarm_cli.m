function rc = flexarm_cli(varargin)
%FLEXARM_CLI  The command line of spec/SEMANTICS.md; returns the exit status.
%   RC = FLEXARM_CLI('run', [SCENARIO.json], '--set', 'KEY=VALUE', ..., '--out', DIR,
%                    '--backend', 'auto'|'oct'|'mex'|'m', '--plot')
%   No SCENARIO means the embedded benchmark (../spec/scenarios/json/benchmark.json
%   next to this toolbox, else the defaults). Each --set overrides one dotted key before
%   validation; the value is a number or a list such as [0.1,2]. Writes DIR/trace.csv
%   and DIR/summary.json (default DIR: out/<scenario name>), each through a temporary
%   file in DIR and a rename, and prints a short summary. --plot also saves the PNGs of
%   FLEXARM_PLOT in DIR.
%   RC: 0 ok; 2 invalid input (nothing written); 3 run stopped (diverged or safety
%   limit; trace and summary still written); 1 anything else.
%   The shell wrapper octave/flexarm calls exit(flexarm_cli(...)).

rc = 1;
try
    rc = flexarm_cli_run(varargin);
catch err
    switch err.identifier
        case 'flexarm:invalid'
            fprintf(2, 'flexarm: invalid input: %s\n', err.message);
            rc = 2;
        case 'flexarm:usage'
            fprintf(2, 'flexarm: %s\n%s', err.message, flexarm_cli_usage());
            rc = 1;
        otherwise
            fprintf(2, 'flexarm: error: %s\n', err.message);
            rc = 1;
    end
end
end
