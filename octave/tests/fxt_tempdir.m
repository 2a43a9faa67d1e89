function d = fxt_tempdir(tag)
%FXT_TEMPDIR  A new empty folder under tempdir for one test.
d = [tempname() '_flexarm_' tag];
mkdir(d);
end
