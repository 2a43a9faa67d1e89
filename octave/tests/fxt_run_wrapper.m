function [rc, text] = fxt_run_wrapper(args)
%FXT_RUN_WRAPPER  Run the shell wrapper octave/flexarm with the shell-quoted ARGS;
%   RC is its exit status, TEXT its standard output and error.
p = fxt_paths();
[rc, text] = system(sprintf('''%s'' %s 2>&1', p.wrapper, args));
end
