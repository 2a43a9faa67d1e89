function [files, figs] = flexarm_plot(res, outdir)
%FLEXARM_PLOT  Plots of a run: tracking, estimates, error, deflection, motor torque.
%   FLEXARM_PLOT(RES) draws five figures for RES = FLEXARM_SIMULATE(...):
%     tracking      q, q_d and theta against t
%     estimates     J_hat and b_hat against the true J_l and b_l (dashed)
%     error         e = q - q_d
%     deflection    theta - q (and the safety limit when one is set)
%     motor_torque  u
%   FILES = FLEXARM_PLOT(RES, OUTDIR) draws them invisibly, saves OUTDIR/<name>.png
%   and closes them; FILES lists the PNG paths. Works headless (octave-cli with the
%   gnuplot toolkit, MATLAB -batch). [FILES, FIGS] keeps the figures open (FIGS is a
%   cell array of figure handles).

tr = res.trace;
sc = res.scenario;
t = tr.t;
save_png = nargin >= 2 && ~isempty(outdir);
is_octave = exist('OCTAVE_VERSION', 'builtin') ~= 0;
if is_octave
    if isempty(available_graphics_toolkits())
        error('flexarm:plot', ['flexarm_plot: Octave has no graphics toolkit here; ' ...
            'install gnuplot (Debian: gnuplot-nox) for headless plots']);
    end
    old_warn = warning('off', 'Octave:gnuplot-graphics');
    cleanup = onCleanup(@() warning(old_warn));
end
if save_png && exist(outdir, 'dir') ~= 7
    mkdir(outdir);
end
visible = 'on';
if save_png
    visible = 'off';
end

names = {'tracking', 'estimates', 'error', 'deflection', 'motor_torque'};
figs = cell(1, numel(names));   % figure handles (objects in MATLAB, numbers in Octave)
title_tail = sprintf(' (%s, %s)', sc.name, res.summary.status);

figs{1} = figure('visible', visible, 'name', 'tracking');
plot(t, tr.q, '-', t, tr.q_ref, '--', t, tr.theta, ':', 'linewidth', 1);
grid on;
xlabel('t [s]'); ylabel('angle [rad]');
legend('q (link)', 'q_d (desired)', '\theta (motor)');
title(['Link tracking' title_tail], 'interpreter', 'none');

figs{2} = figure('visible', visible, 'name', 'estimates');
subplot(2, 1, 1);
plot(t, tr.J_hat, '-', [t(1), t(end)], sc.plant.link_inertia * [1, 1], '--', 'linewidth', 1);
grid on; ylabel('J [kg m^2]');
ylim(flexarm_padded([tr.J_hat; sc.plant.link_inertia]));
legend('J_{hat}', 'J_l (true)', 'location', 'east');
title(['Parameter estimates' title_tail], 'interpreter', 'none');
subplot(2, 1, 2);
plot(t, tr.b_hat, '-', [t(1), t(end)], sc.plant.link_damping * [1, 1], '--', 'linewidth', 1);
grid on; xlabel('t [s]'); ylabel('b [N m s/rad]');
ylim(flexarm_padded([tr.b_hat; sc.plant.link_damping]));
legend('b_{hat}', 'b_l (true)', 'location', 'east');

figs{3} = figure('visible', visible, 'name', 'error');
plot(t, tr.error, '-', 'linewidth', 1);
grid on; xlabel('t [s]'); ylabel('e = q - q_d [rad]');
title(sprintf('Tracking error, rms %.3g rad, max %.3g rad', res.summary.rms_error, ...
    res.summary.max_abs_error), 'interpreter', 'none');

figs{4} = figure('visible', visible, 'name', 'deflection');
d = tr.theta - tr.q;
lim = sc.limits.max_deflection;
if lim > 0
    plot(t, d, '-', [t(1), t(end)], [lim, lim], 'r--', [t(1), t(end)], -[lim, lim], 'r--', 'linewidth', 1);
    legend('\theta - q', 'limit');
else
    plot(t, d, '-', 'linewidth', 1);
end
grid on; xlabel('t [s]'); ylabel('\theta - q [rad]');
title(['Joint deflection' title_tail], 'interpreter', 'none');

figs{5} = figure('visible', visible, 'name', 'motor_torque');
plot(t, tr.motor_torque, '-', t, tr.elastic_torque, '--', 'linewidth', 1);
grid on; xlabel('t [s]'); ylabel('torque [N m]');
legend('u (motor)', '\tau_s (elastic)');
title(['Motor torque' title_tail], 'interpreter', 'none');

files = {};
if save_png
    device = {'-dpng', '-r100'};
    if is_octave && strcmp(graphics_toolkit(), 'gnuplot')
        % gnuplot's own PNG terminal (-dpng would need Ghostscript), sized in pixels.
        device = {'-dpngcairo'};
    end
    files = cell(1, numel(names));
    if is_octave
        old_gs = warning('off', 'print:nogs');   % Ghostscript is not needed for PNG
        cleanup_gs = onCleanup(@() warning(old_gs));
    end
    for i = 1:numel(names)
        set(figs{i}, 'paperunits', 'inches', 'paperposition', [0, 0, 11, 6.5]);
        files{i} = fullfile(outdir, [names{i} '.png']);
        print(figs{i}, device{:}, files{i});
    end
    if nargout < 2
        for i = 1:numel(figs)
            close(figs{i});
        end
    end
end
end
