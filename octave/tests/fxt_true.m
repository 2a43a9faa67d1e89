function fxt_true(cond, varargin)
%FXT_TRUE  Fail (error flexarm:test) with the sprintf message VARARGIN unless COND.
if ~(islogical(cond) || isnumeric(cond)) || isempty(cond) || ~all(cond(:))
    error('flexarm:test', varargin{:});
end
end
