function s = flexarm_did_you_mean(word, choices)
%FLEXARM_DID_YOU_MEAN  ' (did you mean X?)' for the closest of CHOICES to WORD, else '' (internal).
c = flexarm_closest(word, choices);
if isempty(c)
    s = '';
else
    s = [' (did you mean ' c '?)'];
end
end
