// A trial or identification page: the answers open once the stimulus has ended (the live
// viewer in the frame posts 'evakit-trial-end'; a video fires 'ended').
const form = document.getElementById('answers');
const status = document.getElementById('stage-status');
function open(text) {
  if (!form.disabled) return;
  form.disabled = false;
  status.textContent = text;
  const first = form.querySelector('input, select');
  if (first) first.focus();
}
window.addEventListener('message', (ev) => {
  if (ev.origin !== location.origin || !ev.data) return;
  if (ev.data.type === 'evakit-trial-end') {
    // a recording kept under a conflict name (another server wrote its name first): the
    // researcher page lists it; the participant goes on
    open(ev.data.conflict
      ? 'The scene has ended: please answer below, and tell the researcher that the ' +
        'recording was kept under another name.'
      : 'The scene has ended: please answer below.');
  }
  if (ev.data.type === 'evakit-trial-error') open('The scene could not be shown: ' + ev.data.message);
});
const video = document.querySelector('video.stage');
if (video) {
  video.addEventListener('ended', () => open('The clip has ended: please answer below.'));
  video.addEventListener('error', () => open('The clip could not be played: please answer below.'));
}
