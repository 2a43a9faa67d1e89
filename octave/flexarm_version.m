function v = flexarm_version()
%FLEXARM_VERSION  flexarm's version (the project's, as cpp/CMakeLists.txt and the Python package state it).
v = '0.2.0';
end
