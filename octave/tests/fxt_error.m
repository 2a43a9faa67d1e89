function err = fxt_error(what, fn, id, contains)
%FXT_ERROR  Fail unless FN() throws an error with identifier ID whose message contains
%   CONTAINS (when given). Returns the caught error.
err = [];
try
    fn();
catch caught
    err = caught;
end
if isempty(err)
    error('flexarm:test', '%s: expected an error %s, none was thrown', what, id);
end
if ~strcmp(err.identifier, id)
    error('flexarm:test', '%s: expected error id %s, got %s (%s)', what, id, err.identifier, err.message);
end
if nargin >= 4 && isempty(strfind(err.message, contains))
    error('flexarm:test', '%s: message "%s" does not contain "%s"', what, err.message, contains);
end
end
