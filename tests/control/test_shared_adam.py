"""SharedAdam: textbook Adam, with its step counter and moments shared across processes."""
import torch
import torch.multiprocessing as mp

from afrlift.control.net import ActorCritic
from afrlift.control.shared_adam import SharedAdam


def _steps(model, opt, lock, n, seed):
    torch.manual_seed(seed)
    for _ in range(n):
        loss = model(torch.randn(4, 6))[1].pow(2).sum()
        model.zero_grad()
        loss.backward()
        with lock:
            opt.step()


def test_step_counter_is_shared_across_processes():
    torch.manual_seed(0)
    model = ActorCritic()
    model.share_memory()
    opt = SharedAdam(model.parameters(), lr=1e-3)
    before = [p.detach().clone() for p in model.parameters()]
    ctx = mp.get_context("spawn")
    lock = ctx.Lock()
    procs = [ctx.Process(target=_steps, args=(model, opt, lock, 5, k)) for k in range(2)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(timeout=120)
        assert p.exitcode == 0
    assert opt.steps == 10
    assert any(not torch.equal(a, b) for a, b in zip(before, model.parameters()))
    st = opt.state[next(model.parameters())]
    assert st["exp_avg_sq"].abs().sum() > 0 and st["step"].is_shared()


def test_update_equals_torch_adam():
    torch.manual_seed(1)
    a, b = ActorCritic(), ActorCritic()
    b.load_state_dict(a.state_dict())
    oa, ob = SharedAdam(a.parameters(), lr=1e-2), torch.optim.Adam(b.parameters(), lr=1e-2)
    for _ in range(5):
        x = torch.randn(8, 6)
        for m, o in ((a, oa), (b, ob)):
            o.zero_grad()
            m(x)[0].pow(2).mean().backward()
            o.step()
    for pa, pb in zip(a.parameters(), b.parameters()):
        torch.testing.assert_close(pa, pb, rtol=1e-5, atol=1e-6)


def test_loading_state_keeps_it_shared():
    model = ActorCritic()
    opt = SharedAdam(model.parameters())
    model(torch.randn(2, 6))[1].sum().backward()
    opt.step()
    sd = opt.state_dict()
    opt2 = SharedAdam(ActorCritic().parameters())
    opt2.load_state_dict(sd)
    assert opt2.steps == 1
    assert all(s["exp_avg"].is_shared() and s["step"].is_shared() for s in opt2.state.values())
