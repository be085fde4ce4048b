// dualtile dashboard: progressive enhancement of server-rendered pages.
// Every page works as plain HTML forms; this adds live updates from the
// server-sent events at /api/events (sent with the session cookie) and a
// preview that does not leave the form. No dependencies, no build step.
(function () {
  'use strict';

  // Fetches are chained so fragments are applied in the order the events came.
  var chain = Promise.resolve();
  function later(task) { chain = chain.then(task).catch(function () {}); }

  function html(url) {
    return fetch(url, { credentials: 'same-origin', headers: { Accept: 'text/html' } })
      .then(function (r) { return r.ok ? r.text() : null; });
  }

  function element(markup, wrapper) {
    var box = document.createElement(wrapper || 'div');
    box.innerHTML = markup;
    return box.firstElementChild;
  }

  // States seen live, per job, for people and tests to read: "7:ready 7:printing".
  function note(id, state) {
    var root = document.documentElement;
    root.dataset.liveStates = ((root.dataset.liveStates || '') + ' ' + id + ':' + state).trim();
  }

  function showProgress(scope, p) {
    if (!scope) return;
    var bar = scope.querySelector('progress');
    if (bar) bar.value = p.progress;
    var stage = scope.querySelector('.stage');
    if (!stage) return;
    var pct = Math.round(p.progress * 100) + '%';
    stage.textContent = p.stage ? p.stage + ' ' + Math.round((p.stage_progress || 0) * 100) + '% (' + pct + ' overall)' : pct;
  }

  function onJob(job) {
    note(job.id, job.state);
    var tbody = document.querySelector('#queue tbody');
    if (tbody) {
      later(function () {
        return html('/queue/rows/' + job.id).then(function (markup) {
          if (markup === null) return;
          var row = element(markup, 'tbody');
          var old = document.getElementById('job-' + job.id);
          if (old) old.replaceWith(row); else tbody.prepend(row);
          var empty = document.getElementById('empty');
          if (empty) empty.remove();
        });
      });
    }
    var body = document.getElementById('job-body');
    if (body && body.dataset.job === String(job.id)) {
      later(function () {
        return html('/jobs/' + job.id + '?fragment=1').then(function (markup) {
          var cur = document.getElementById('job-body');
          if (markup !== null && cur) cur.replaceWith(element(markup));
        });
      });
    }
  }

  function onProgress(p) {
    var row = document.getElementById('job-' + p.job);
    if (row) showProgress(row.querySelector('.progress'), p);
    var body = document.getElementById('job-body');
    if (body && body.dataset.job === String(p.job)) showProgress(body.querySelector('.progress'), p);
  }

  var printersDue = false;
  function onPrinter() {
    if (!document.getElementById('printers-body') || printersDue) return;
    printersDue = true;
    setTimeout(function () {
      later(function () {
        printersDue = false;
        return html('/printers?fragment=1').then(function (markup) {
          var cur = document.getElementById('printers-body');
          if (markup !== null && cur) cur.replaceWith(element(markup));
        });
      });
    }, 500);
  }

  function connect() {
    if (!document.querySelector('[data-live]') || !window.EventSource) return;
    var events = new EventSource('/api/events');
    events.addEventListener('open', function () { document.documentElement.dataset.live = 'open'; });
    events.addEventListener('job', function (e) { onJob(JSON.parse(e.data).job); });
    events.addEventListener('progress', function (e) { onProgress(JSON.parse(e.data)); });
    events.addEventListener('printer', function (e) { onPrinter(JSON.parse(e.data).printer); });
  }

  // The new-design form: offer only the profiles that can make the target
  // and the materials that suit the profile.
  function filterMachines(form) {
    var target = (form.querySelector('input[name=target]:checked') || {}).value || 'panel';
    var profile = form.querySelector('#profile');
    var material = form.querySelector('#material');
    if (!profile || !material) return;
    var fits = { laser: ['laser'], panel: ['fdm', 'sla'], shell: ['fdm', 'sla'] }[target] || ['fdm', 'sla', 'laser'];
    pick(profile, function (o) { return fits.indexOf(o.dataset.kind) >= 0; });
    var kind = profile.selectedOptions[0] ? profile.selectedOptions[0].dataset.kind : 'fdm';
    var wanted = { fdm: 'filament', sla: 'resin', laser: 'sheet' }[kind];
    pick(material, function (o) { return o.dataset.kind === wanted; });
    form.querySelectorAll('[data-for-target]').forEach(function (el) {
      el.hidden = el.dataset.forTarget.split(' ').indexOf(target) < 0;
    });
  }

  function pick(select, ok) {
    var first = null;
    Array.prototype.forEach.call(select.options, function (o) {
      o.disabled = !ok(o);
      o.hidden = o.disabled;
      if (!o.disabled && first === null) first = o;
    });
    if (select.selectedOptions[0] && select.selectedOptions[0].disabled && first) first.selected = true;
  }

  function placeErrors(form, section) {
    form.querySelectorAll('.field-error').forEach(function (el) { el.textContent = ''; });
    section.querySelectorAll('li[data-field]').forEach(function (li) {
      var slot = form.querySelector('.field-error[data-for="' + li.dataset.field + '"]');
      if (slot) slot.textContent = (slot.textContent ? slot.textContent + '; ' : '') + li.lastChild.textContent;
    });
  }

  function compute(form, button, url) {
    var section = document.getElementById('preview');
    button.disabled = true;
    section.innerHTML = '<p class="muted">computing…</p>';
    section.dataset.busy = 'true';
    fetch(url, { method: 'POST', body: new FormData(form), credentials: 'same-origin' })
      .then(function (r) { return r.text(); })
      .then(function (markup) {
        var fresh = element(markup);
        document.getElementById('preview').replaceWith(fresh);
        placeErrors(form, fresh);
      })
      .catch(function (e) { section.textContent = 'The preview failed: ' + e; })
      .then(function () { button.disabled = false; });
  }

  function designForm() {
    var form = document.getElementById('design-form');
    if (!form) return;
    form.addEventListener('change', function () { filterMachines(form); });
    filterMachines(form);
    [['preview-button', '/new/preview?fragment=1'], ['suggest-button', '/new/suggest?fragment=1']].forEach(function (b) {
      var button = document.getElementById(b[0]);
      if (!button) return;
      button.addEventListener('click', function (e) {
        e.preventDefault();
        compute(form, button, b[1]);
      });
    });
  }

  document.addEventListener('DOMContentLoaded', function () {
    connect();
    designForm();
  });
})();
