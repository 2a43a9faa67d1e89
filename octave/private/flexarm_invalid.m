function flexarm_invalid(key, rule)
%FLEXARM_INVALID  Throw the flexarm:invalid error 'KEY: RULE' (internal).
error('flexarm:invalid', '%s', [key ': ' rule]);
end
